//! The crate's one error type.

use std::path::PathBuf;
use thiserror::Error;

/// A bad field of a scene element: the field's name and what is wrong with its value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// The field (as spelled in the TOML format), e.g. `"ior"`.
    pub field: &'static str,
    /// What is wrong, e.g. `"must be > 0"`.
    pub message: String,
}

impl FieldError {
    pub(crate) fn new(field: &'static str, message: impl Into<String>) -> Self {
        FieldError {
            field,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.field, self.message)
    }
}

/// Everything that can go wrong when building, loading or rendering a scene.
#[derive(Debug, Error)]
pub enum SppmError {
    /// A scene file is malformed: a TOML syntax error, a missing, unknown or invalid field,
    /// or a mesh it names that cannot be loaded. `line` is 1-based.
    #[error("{file}:{line}: {}{message}", if context.is_empty() { String::new() } else { format!("{context}: ") })]
    Scene {
        /// The scene file as given.
        file: PathBuf,
        /// The line of the offending key or value.
        line: usize,
        /// The element, e.g. `material "glass"` or `object 3 (sphere)`; may be empty.
        context: String,
        /// What is wrong, e.g. `ior must be > 0`.
        message: String,
    },
    /// A scene file cannot be read (missing, a directory, no permission, not UTF-8).
    #[error("{}: {message}", file.display())]
    Unreadable {
        /// The scene file as given.
        file: PathBuf,
        /// What went wrong, e.g. `cannot read the scene: No such file or directory`.
        message: String,
    },
    /// A mesh file (OBJ or PLY) cannot be read or parsed.
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Mesh {
        /// The mesh file.
        file: PathBuf,
        /// The line (ASCII formats) where parsing failed, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A scene element built in code has an invalid field.
    #[error("{element}: {error}")]
    Invalid {
        /// The element, e.g. `object 2 (sphere)`, `light 0 (spot)`, `camera`.
        element: String,
        /// The field and the problem.
        error: FieldError,
    },
    /// `Scene::builtin` was given a name it does not know.
    #[error("unknown built-in scene \"{name}\" (known: {})", known.join(", "))]
    UnknownScene {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: Vec<&'static str>,
    },
    /// A render option is out of range.
    #[error("render option {name} {reason}")]
    BadOption {
        /// The option, e.g. `width`.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The photon editor reported a failure.
    #[error("photon editor failed in frame {frame}, iteration {iteration}: {message}")]
    Editor {
        /// The frame being rendered.
        frame: usize,
        /// The iteration within the frame (0-based).
        iteration: usize,
        /// The editor's message.
        message: String,
    },
    /// An output file could not be written (nothing is left at `path` then).
    #[error("{}: {message}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
