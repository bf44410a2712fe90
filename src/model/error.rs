//! The library's error type for the orchestration layers (sweeps, model B
//! set-up, output files). The model itself has its own enums (`TireError`,
//! `GeometryError`, `LaminateError`, `ModelError`), carried here unchanged;
//! `anyhow` stays at the edge, in the CLI.

use crate::model::design::ModelError;
use crate::model::geometry::GeometryError;
use crate::model::tire::TireError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Tire(#[from] TireError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Bad input: the message names the key, flag or file and what was expected.
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Csv(#[from] csv::Error),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error("drawing the plot: {0}")]
    Plot(String),
    #[error(transparent)]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// A stop was requested ([`request_stop`], Ctrl-C in the binary): what
    /// was kept and how to go on.
    #[error("interrupted: {0}")]
    Interrupted(String),
}

static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Ask long runs (a sweep, a refinement) to stop after the batch in
/// flight, keeping every finished row. Only sets a flag, so a signal
/// handler may call it; the library installs no handler itself.
pub fn request_stop() {
    STOP.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Has [`request_stop`] been called?
pub fn stop_requested() -> bool {
    STOP.load(std::sync::atomic::Ordering::SeqCst)
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// An [`Error::Input`] from a format string (the library's `anyhow!`).
#[macro_export]
macro_rules! input_err {
    ($($t:tt)*) => { $crate::model::error::Error::Input(format!($($t)*)) };
}

/// Return an [`Error::Input`] (the library's `bail!`).
#[macro_export]
macro_rules! bail_input {
    ($($t:tt)*) => { return Err($crate::input_err!($($t)*)) };
}

/// Prefix an error with what was being done, as an [`Error::Input`].
pub(crate) trait Context<T> {
    fn context(self, msg: impl std::fmt::Display) -> Result<T>;
    fn with_context<M: std::fmt::Display>(self, msg: impl FnOnce() -> M) -> Result<T>;
}

impl<T, E: std::fmt::Display> Context<T> for std::result::Result<T, E> {
    fn context(self, msg: impl std::fmt::Display) -> Result<T> {
        self.map_err(|e| Error::Input(format!("{msg}: {e}")))
    }
    fn with_context<M: std::fmt::Display>(self, msg: impl FnOnce() -> M) -> Result<T> {
        self.map_err(|e| Error::Input(format!("{}: {e}", msg())))
    }
}

impl<T> Context<T> for Option<T> {
    fn context(self, msg: impl std::fmt::Display) -> Result<T> {
        self.ok_or_else(|| Error::Input(msg.to_string()))
    }
    fn with_context<M: std::fmt::Display>(self, msg: impl FnOnce() -> M) -> Result<T> {
        self.ok_or_else(|| Error::Input(msg().to_string()))
    }
}
