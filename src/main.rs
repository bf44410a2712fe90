use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = tiresweep::cli::Cli::parse();
    match tiresweep::cli::run(cli) {
        Ok(code) => code,
        // the reader of standard output stopped reading (`| head -1`): the
        // command's work is done (files are written before the printing), so
        // end quietly with the status it would have had
        Err(e) if e.chain().any(tiresweep::output::is_broken_pipe) => ExitCode::SUCCESS,
        Err(e) => {
            tiresweep::note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
