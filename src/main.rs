//! The `spikewalk` command: parses the command line and calls the library (`cli/`, one
//! file per subcommand). Only this binary prints, handles signals and sets the exit status.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let parsed = cli::Cli::parse();
    match cli::run(parsed) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", cli::error_line(&err));
            std::process::ExitCode::from(cli::exit_code(&err))
        }
    }
}
