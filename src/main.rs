//! The `pneuflutter` command line: parses arguments, calls the library, prints and writes.

mod cli;

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    pneuflutter::linalg::sequential_kernels();
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            // A cause the message before it already quotes is not repeated.
            let mut shown = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !shown.contains(&c) {
                    eprintln!("  caused by: {c}");
                }
                shown = c;
            }
            std::process::ExitCode::FAILURE
        }
    }
}

/// `pneuflutter ... | head` must end quietly, like other Unix tools, not panic on the closed pipe.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any other thread exists; it only restores the
    // default disposition of SIGPIPE, which the Rust runtime set to "ignore".
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
