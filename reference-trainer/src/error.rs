//! The trainer's one error type, used by every layer. Each refusal is of a
//! kind a caller can match on, and its message (what `rmrl-gts` prints)
//! names the file, run, option or value it is about.

use std::fmt;
use std::path::{Path, PathBuf};

/// Why the trainer refused or failed.
#[derive(Debug)]
pub enum Error {
    /// A file or folder could not be read or written.
    Io { path: PathBuf, source: std::io::Error },
    /// A file's contents do not parse (CSV, JSON, TOML) or fail a check.
    Content { path: PathBuf, message: String },
    /// A configuration, plan, option or request that is refused: its message
    /// says which value and why.
    Invalid(String),
    /// A run folder whose state forbids the request: held by another process,
    /// unfinished, or its files disagree with its checkpoint.
    Run(String),
    /// The curriculum engine refused a call, with what the trainer was doing.
    Engine { doing: String, source: rmrl_gts_core::Error },
    /// A benchmark this build or machine cannot run (MuJoCo missing, a CPU path absent).
    Unavailable(String),
    /// A figure could not be drawn or written.
    Plot(String),
    /// An error with where it happened in front (a file, an arm of a plan).
    Context { context: String, source: Box<Error> },
    /// Text could not be formatted (writing to a String does not fail; a
    /// formatting trait may).
    Format(fmt::Error),
}

impl From<fmt::Error> for Error {
    fn from(e: fmt::Error) -> Self {
        Error::Format(e)
    }
}

/// What every fallible function of the trainer returns.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// `self` with `context` in front of its message: "context: message".
    pub fn context(self, context: impl fmt::Display) -> Error {
        Error::Context { context: context.to_string(), source: Box::new(self) }
    }

    /// The innermost error, past every context.
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Content { path, message } => write!(f, "{}: {message}", path.display()),
            Error::Invalid(m) | Error::Run(m) | Error::Unavailable(m) | Error::Plot(m) => f.write_str(m),
            Error::Engine { doing, source } => write!(f, "{doing}: {source}"),
            Error::Context { context, source } => write!(f, "{context}: {source}"),
            Error::Format(e) => write!(f, "formatting: {e}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            Error::Engine { source, .. } => Some(source),
            Error::Context { source, .. } => Some(source.as_ref()),
            Error::Format(e) => Some(e),
            _ => None,
        }
    }
}

/// `Error::Io` of `path`, for `map_err`.
pub fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io { path: path.to_path_buf(), source }
}

/// `Error::Content` of `path` (a parser's or checker's message), for `map_err`.
pub fn content<E: fmt::Display>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Content { path: path.to_path_buf(), message: e.to_string() }
}

/// `Error::Engine` while `doing` something, for `map_err`.
pub fn engine(doing: impl fmt::Display) -> impl Fn(rmrl_gts_core::Error) -> Error {
    let doing = doing.to_string();
    move |source| Error::Engine { doing: doing.clone(), source }
}

/// `Error::Invalid` of a formatted message.
macro_rules! invalid {
    ($($arg:tt)*) => { $crate::error::Error::Invalid(format!($($arg)*)) };
}

/// `Error::Run` of a formatted message.
macro_rules! run_state {
    ($($arg:tt)*) => { $crate::error::Error::Run(format!($($arg)*)) };
}

pub(crate) use {invalid, run_state};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_the_ones_the_command_line_prints() {
        let missing = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        let e = io(Path::new("runs/a/config.toml"))(missing).context("arm uniform");
        assert_eq!(e.to_string(), "arm uniform: runs/a/config.toml: No such file");
        assert!(matches!(e.root(), Error::Io { .. }));
        assert!(std::error::Error::source(&e).is_some());
        let e = engine("engine config")(rmrl_gts_core::Error::InvalidDelta);
        assert_eq!(e.to_string(), "engine config: delta must lie in [0, 1]");
        assert_eq!(invalid!("--episodes must be at least {}", 1).to_string(), "--episodes must be at least 1");
        assert_eq!(
            content::<&str>(Path::new("x.csv"))("row 2 holds a value that is not finite").to_string(),
            "x.csv: row 2 holds a value that is not finite"
        );
    }
}
