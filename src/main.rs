use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = tiresweep::cli::Cli::parse();
    match tiresweep::cli::run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
