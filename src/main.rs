//! The `bifur` command: a thin layer over the library (see `src/cli/`).

mod cli;

fn main() {
    // Die quietly on a closed pipe (`bifur ... | head`) instead of
    // panicking in `println!`, as command-line tools do.
    #[cfg(unix)]
    // SAFETY: resetting a signal disposition to its default at start-up,
    // before any thread exists, has no preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::run());
}
