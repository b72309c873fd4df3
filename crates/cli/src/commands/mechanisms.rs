//! `jawlink mechanisms`.

use super::{Context, Status};

/// Runs `jawlink mechanisms`.
pub fn run(ctx: &mut Context) -> Status {
    ctx.status
}
