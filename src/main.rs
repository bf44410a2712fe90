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
    // glibc maps every block above 128 kB afresh and hands freed heap tops
    // above 128 kB back to the kernel: each design of a sweep then pays page
    // faults for its contact compliance (192 x 192) and factors, about 60
    // per design (docs/performance.md). Blocks up to 4 MB come from the
    // heap and 8 MB of free top stay mapped instead (the bound on what a
    // run keeps beyond its live data).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before any
    // thread exists
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 4 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 8 << 20);
    }
    // a panic inside one design of a sweep becomes that design's status
    // (caught by the library); printed, it would garble the progress bar
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !tiresweep::study::sweep::stages::in_design() {
            previous(info);
        }
    }));
    // Ctrl-C: a sweep stops after the batch in flight and says what it
    // kept; a second Ctrl-C ends the process at once
    #[cfg(unix)]
    // SAFETY: the handler only stores an atomic flag and restores the
    // default disposition, both async-signal-safe
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_interrupt as *const () as libc::sighandler_t,
        );
    }
    let cli = tiresweep::cli::Cli::parse();
    match tiresweep::cli::run(cli) {
        Ok(code) => code,
        // the reader of standard output stopped reading (`| head -1`): the
        // command's work is done (files are written before the printing), so
        // end quietly with the status it would have had
        Err(e) if e.chain().any(tiresweep::report::output::is_broken_pipe) => ExitCode::SUCCESS,
        Err(e)
            if e.chain().any(|c| {
                matches!(
                    c.downcast_ref(),
                    Some(tiresweep::model::error::Error::Interrupted(_))
                )
            }) =>
        {
            tiresweep::note!("{e:#}");
            ExitCode::from(130)
        }
        Err(e) => {
            tiresweep::note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

#[cfg(unix)]
extern "C" fn on_interrupt(_: libc::c_int) {
    tiresweep::model::error::request_stop();
    // SAFETY: signal() is async-signal-safe; the next Ctrl-C kills
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_DFL);
    }
}
