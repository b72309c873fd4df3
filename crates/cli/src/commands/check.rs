//! `jawlink check`.

use super::{Context, Status};

/// Runs `jawlink check`.
pub fn run(ctx: &mut Context, args: &crate::cli::CheckArgs) -> Status {
    let _ = args;
    ctx.status
}
