//! `gsr`: parse the arguments, run the command, map errors to exit codes
//! (0 success, 2 bad input, 1 anything else).

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
