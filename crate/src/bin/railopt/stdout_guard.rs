//! Standard output that never panics. `println!` and `print!` of the standard library panic
//! when stdout is closed (`railopt … | head -c 10`) or full (`> /dev/full`); `main.rs`
//! shadows both macros for every module of the binary with versions that call [`write`]:
//! a closed pipe ends the program quietly with exit code 0 (like `cat` or `seq` stopped by
//! `head`, without the SIGPIPE death), any other error (ENOSPC, EIO) with a message on
//! stderr and exit code 1. [`flush`] at the end of `main` reports the last buffered bytes.

use std::io::Write;

fn failed(error: &std::io::Error) -> ! {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("railopt: writing to standard output failed: {error}");
    std::process::exit(1);
}

/// Writes formatted text to stdout; on failure ends the program (module docs).
pub fn write(arguments: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(error) = stdout.write_fmt(arguments) {
        failed(&error);
    }
}

/// Flushes stdout; a failure ends the program like a failed [`write`].
pub fn flush() {
    if let Err(error) = std::io::stdout().lock().flush() {
        failed(&error);
    }
}
