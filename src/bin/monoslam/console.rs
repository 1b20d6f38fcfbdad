//! Writing to the terminal without panicking: `println!` panics when stdout is a closed pipe
//! (`monoslam tracks info T | head -1`) or a full device. Here a closed pipe ends the program
//! quietly with status 0 (the reader has what it wanted; the outputs were written before any
//! printing), and any other failure says so on stderr, if it can, and exits with status 1.

use std::fmt::Arguments;
use std::io::{ErrorKind, Write};

/// Writes `args` to stdout, or ends the program as the module says.
pub fn out(args: Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        fail("stdout", &e);
    }
}

/// Writes `args` to stderr; if stderr itself cannot be written, ends the program (status 1).
pub fn err(args: Arguments) {
    let mut stderr = std::io::stderr().lock();
    if let Err(e) = stderr.write_fmt(args).and_then(|()| stderr.flush()) {
        fail("stderr", &e);
    }
}

fn fail(stream: &str, e: &std::io::Error) -> ! {
    if e.kind() == ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    let _ = writeln!(std::io::stderr(), "monoslam: cannot write to {stream}: {e}");
    std::process::exit(1);
}

/// `println!` that does not panic (see the module).
#[macro_export]
macro_rules! outln {
    () => { $crate::console::out(format_args!("\n")) };
    ($($t:tt)*) => { $crate::console::out(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` that does not panic.
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::console::out(format_args!($($t)*)) };
}

/// `eprintln!` that does not panic.
#[macro_export]
macro_rules! errln {
    () => { $crate::console::err(format_args!("\n")) };
    ($($t:tt)*) => { $crate::console::err(format_args!("{}\n", format_args!($($t)*))) };
}

/// `eprint!` that does not panic.
#[macro_export]
macro_rules! err {
    ($($t:tt)*) => { $crate::console::err(format_args!($($t)*)) };
}
