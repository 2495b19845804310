//! The `railopt` command line (native only). Each sub-command lives in its own module;
//! exit code 0 on success, 2 on invalid input (a malformed study, file or argument),
//! 1 on any other failure. `println!` and `print!` are shadowed below for every module so
//! a closed or full stdout never panics ([`stdout_guard`]).

#[cfg(not(target_arch = "wasm32"))]
macro_rules! println {
    () => { $crate::stdout_guard::write(format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::stdout_guard::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

#[cfg(not(target_arch = "wasm32"))]
macro_rules! print {
    ($($arg:tt)*) => { $crate::stdout_guard::write(format_args!($($arg)*)) };
}

#[cfg(not(target_arch = "wasm32"))]
mod stdout_guard;

#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod cmd_bench_glods;
#[cfg(not(target_arch = "wasm32"))]
mod cmd_optimize;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    let code = cli::run();
    stdout_guard::flush();
    code
}

#[cfg(target_arch = "wasm32")]
fn main() {}
