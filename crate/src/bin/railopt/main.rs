//! The `railopt` command line (native only). Each sub-command lives in its own module;
//! exit code 0 on success, 2 on invalid input (a malformed study, file or argument),
//! 1 on any other failure.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::run()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
