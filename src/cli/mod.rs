//! The command-line front end: one module per command, shared argument groups in [`args`].

/// `writeln!` into a String.
macro_rules! outln {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

pub mod args;
pub mod bench;
pub mod compare;
pub mod gallery;
pub mod info;
pub mod merge;
pub mod quality;
pub mod render;
pub mod trace;
pub mod view;

/// Prints to stdout; a closed pipe (`rayme info x | head`) is not an error worth a panic.
pub fn print_stdout(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
