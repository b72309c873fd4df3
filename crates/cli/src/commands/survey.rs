//! `jawlink survey`.

use super::{Context, Status};

/// Runs `jawlink survey`.
pub fn run(ctx: &mut Context, args: &crate::cli::SurveyArgs) -> Status {
    let _ = args;
    ctx.status
}
