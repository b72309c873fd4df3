//! The `jawlink` command; all logic lives in the library.
fn main() -> std::process::ExitCode {
    jawlink::main()
}
