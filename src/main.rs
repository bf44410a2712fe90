use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Mesa's Vulkan drivers print "error: XDG_RUNTIME_DIR is invalid or not
    // set" when probed without a session (CI, batch nodes), which reads like
    // one of our errors; the GPU backend never uses a display, so any folder
    // will do. Set here, before any thread exists, and only when unset.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: single-threaded at this point (nothing has been spawned)
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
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
