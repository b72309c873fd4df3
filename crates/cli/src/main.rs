//! The `jawlink` command (in progress).
fn main() {}
