//! `jawlink import`.

use super::{Context, Status};

/// Runs `jawlink import`.
pub fn run(ctx: &mut Context, args: &crate::cli::ImportArgs) -> Status {
    let _ = args;
    ctx.status
}
