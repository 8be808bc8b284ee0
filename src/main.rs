use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = spikewalk::cli::Cli::parse();
    match spikewalk::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", spikewalk::cli::error_line(&err));
            std::process::ExitCode::from(spikewalk::cli::exit_code(&err))
        }
    }
}
