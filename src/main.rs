use clap::Parser;

// While `Command` has no variants `Cli` is uninhabited, so rustc calls the code after
// `parse` unreachable. Drop this once the first subcommand lands.
#[allow(unreachable_code, unused_variables)]
fn main() -> std::process::ExitCode {
    let cli = spikewalk::cli::Cli::parse();
    match spikewalk::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
