//! One error type for every command: a message, and the file it concerns when there is one.
//! `main` prints it as a single line, `caustic: FILE: problem`, and exits with status 1.

use std::fmt;
use std::path::{Path, PathBuf};

/// A failed command.
#[derive(Debug)]
pub struct CliError {
    /// The file the problem is in, if any.
    pub file: Option<PathBuf>,
    /// What went wrong, one line.
    pub message: String,
}

impl CliError {
    /// An error not tied to a file.
    pub fn msg(message: impl Into<String>) -> Self {
        CliError {
            file: None,
            message: message.into(),
        }
    }

    /// An error about `file`.
    pub fn file(file: impl AsRef<Path>, message: impl Into<String>) -> Self {
        CliError {
            file: Some(file.as_ref().to_path_buf()),
            message: message.into(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // keep it on one line whatever the source error printed
        let msg = self.message.replace('\n', " ");
        match &self.file {
            Some(p) => write!(f, "{}: {msg}", p.display()),
            None => f.write_str(&msg),
        }
    }
}

impl std::error::Error for CliError {}

/// Shorthand for command results.
pub type CliResult<T> = Result<T, CliError>;

/// A number for a message: plain (`0.25`, `1200`) when that is short, else in exponent form
/// (`1e300`, `2.5e-12`), so that no message spells out hundreds of digits.
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_stay_short() {
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(-1200.0), "-1200");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-2.5e-12), "-2.5e-12");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
        assert!(num(std::f64::consts::PI * 1e14).len() < 20);
    }
}
