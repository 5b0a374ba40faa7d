//! One structured error type for the whole library. Each variant says whose
//! fault it was and where: the file, line, column and key when a file is to
//! blame, so that a user can go straight to the mistake.

use std::path::PathBuf;

/// Everything that can go wrong in Gloss. New variants may come, so a
/// `match` needs a `_` arm; [`Error::kind`] is the closed summary a
/// binding maps to its own exception classes.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A scene file is malformed: bad syntax, an unknown key, a wrong type or value.
    /// `line` and `column` are 1-based; 0 when unknown.
    #[error("{}:{line}:{column}: {message}", file.display())]
    Scene {
        /// The scene file, as given.
        file: PathBuf,
        /// 1-based line; 0 when unknown.
        line: usize,
        /// 1-based column, in characters; 0 when unknown.
        column: usize,
        /// What is wrong; about a key, prefixed with its path (`objects[0].mesh: …`).
        message: String,
    },

    /// A mesh file (OBJ, MTL, glTF) is malformed. `line` is 1-based; 0 when
    /// unknown or meaningless (a binary file), and then not printed.
    #[error("{}{}: {message}", file.display(), if *line > 0 { format!(":{line}") } else { String::new() })]
    Mesh {
        /// The mesh file, as given.
        file: PathBuf,
        /// 1-based line; 0 when unknown or meaningless.
        line: usize,
        /// What is wrong.
        message: String,
    },

    /// A mesh built in code breaks an invariant of [`Mesh`](crate::Mesh)
    /// (checked by [`Mesh::new`](crate::Mesh::new) and [`MeshParts::validate`](crate::MeshParts::validate)).
    #[error("mesh '{mesh}': {what}")]
    InvalidMesh {
        /// The mesh's name.
        mesh: String,
        /// The broken invariant, e.g. `3 normals for 4 vertices`.
        what: String,
    },

    /// An image could not be decoded or encoded.
    #[error("{}: {message}", path.display())]
    Image {
        /// The image file, as given.
        path: PathBuf,
        /// The decoder's or encoder's complaint.
        message: String,
    },

    /// A value given through the API (or the command line) is out of range.
    #[error("invalid {what}: {message}")]
    Invalid {
        /// What the value is, e.g. `"image size"`, `"threads"`.
        what: &'static str,
        /// Why it is refused.
        message: String,
    },

    /// A request exceeds a limit (image size, triangle count, memory); the
    /// message names the bound ([`limit`](crate::limit), [`Limits`](crate::Limits)).
    #[error("limit exceeded: {0}")]
    Limit(String),

    /// The render was stopped by [`Progress::cancel`](crate::Progress::cancel)
    /// before it finished.
    #[error("the render was cancelled")]
    Cancelled,

    /// A bug in Gloss: a panic inside the library, caught at its boundary
    /// (the renderer's entry points) instead of unwinding into the caller.
    #[error("internal error (a bug in Gloss, please report it): {0}")]
    Internal(String),
}

/// `Result` with the Gloss [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What kind of failure an [`Error`] is: the coarse, stable classification
/// (a Python binding maps these to `OSError`, `ValueError`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A file could not be read or written ([`Error::Io`]).
    Io,
    /// A file's content is malformed: a scene, mesh or image file
    /// ([`Error::Scene`], [`Error::Mesh`], [`Error::Image`]).
    Format,
    /// A value given through the API is out of range or inconsistent
    /// ([`Error::Invalid`], [`Error::InvalidMesh`]).
    Invalid,
    /// A request exceeds a limit ([`Error::Limit`]).
    Limit,
    /// The caller stopped the work ([`Error::Cancelled`]).
    Cancelled,
    /// A bug in Gloss ([`Error::Internal`]).
    Internal,
}

impl Error {
    /// The kind of failure, for callers that branch on it.
    ///
    /// ```
    /// use gloss::{ErrorKind, Renderer, Scene};
    ///
    /// // A 0×0 frame is a value out of range, not a file problem.
    /// let mut scene = Scene::default();
    /// scene.settings.width = 0;
    /// let err = Renderer::new(1)?.render(&scene).unwrap_err();
    /// assert_eq!(err.kind(), ErrorKind::Invalid);
    ///
    /// // A frame over the largest side is a limit.
    /// let err = gloss::default_scene(gloss::limit::MAX_FRAME_SIDE + 1, 1).unwrap_err();
    /// assert_eq!(err.kind(), ErrorKind::Limit);
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Io { .. } => ErrorKind::Io,
            Error::Scene { .. } | Error::Mesh { .. } | Error::Image { .. } => ErrorKind::Format,
            Error::InvalidMesh { .. } | Error::Invalid { .. } => ErrorKind::Invalid,
            Error::Limit(_) => ErrorKind::Limit,
            Error::Cancelled => ErrorKind::Cancelled,
            Error::Internal(_) => ErrorKind::Internal,
        }
    }

    /// [`Error::Internal`] of a caught panic, with its message.
    pub(crate) fn from_panic(panic: &(dyn std::any::Any + Send)) -> Error {
        let message = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        Error::Internal(message)
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Optimal-string-alignment distance (Levenshtein plus adjacent
/// transpositions), for the "did you mean" of a misspelt key or value.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// The candidate closest to `word`, if it is close: at most 2 edits and at
/// most a third of the candidate's length (at least 1); case is ignored.
pub(crate) fn closest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let lower = word.to_lowercase();
    candidates
        .iter()
        .map(|c| (edit_distance(&lower, c), *c))
        .filter(|(d, c)| *d <= 2 && *d <= (c.chars().count() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// `; did you mean "x"?` for a near miss ([`closest`]); else, for a word
/// of three letters or more that is part of candidates (`sphere` of
/// `uv_sphere` and `icosphere`), `; did you mean "x" or "y"?`; else the
/// empty string.
pub(crate) fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    if let Some(c) = closest(word, candidates) {
        return format!("; did you mean \"{c}\"?");
    }
    let lower = word.to_lowercase();
    let parts: Vec<String> = candidates
        .iter()
        .filter(|c| lower.chars().count() >= 3 && c.contains(lower.as_str()))
        .map(|c| format!("\"{c}\""))
        .collect();
    match parts.len() {
        0 => String::new(),
        _ => format!("; did you mean {}?", parts.join(" or ")),
    }
}
