//! The `jawlink` command; all logic lives in the library.

// Surveys allocate a few small reports per specimen, millions in all: mimalloc's thread-local
// size classes make that a small part of a run instead of a quarter of it.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    jawlink::main()
}
