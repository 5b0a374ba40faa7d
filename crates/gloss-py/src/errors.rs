//! Library errors → the Python exceptions of `gloss/_errors.py`
//! (docs/python.md, "Errors"), and Rust panics → `GlossError`, never an
//! abort of the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;

/// Runs `f`, turning a panic into `GlossError("internal error …")`.
pub fn guard<T>(f: impl FnOnce() -> gloss::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(e)),
        Err(panic) => Err(internal(&panic_message(&panic))),
    }
}

/// The text of a caught panic.
pub fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// `GlossError` for a bug in Gloss.
pub fn internal(message: &str) -> PyErr {
    raise(
        "GlossError",
        vec![],
        format!("internal error (a bug in Gloss, please report it): {message}"),
    )
}

/// The key path a scene-file message starts with (`objects[0].mesh: …`),
/// if it starts with one.
pub fn key_of(message: &str) -> Option<&str> {
    let (key, _) = message.split_once(": ")?;
    is_key_path(key).then_some(key)
}

fn is_key_path(key: &str) -> bool {
    key.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'))
}

/// The key a scene-file message is about: its leading key path, or for
/// `"name": unknown key in table…` the path `table.name`.
pub fn message_key(message: &str) -> Option<String> {
    if let Some(k) = key_of(message) {
        // `table: missing key "name"`: the key that is missing.
        let rest = &message[k.len() + 2..];
        if let Some(name) = rest
            .strip_prefix("missing key \"")
            .and_then(|r| r.split_once('"'))
            .map(|(name, _)| name)
        {
            return Some(format!("{k}.{name}"));
        }
        return Some(k.to_string());
    }
    let rest = message.strip_prefix('"')?;
    let (name, rest) = rest.split_once("\": unknown key in ")?;
    let table: String = rest
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'))
        .collect();
    let top = rest.starts_with("the top-level table");
    Some(if !top && is_key_path(&table) {
        format!("{table}.{name}")
    } else {
        name.to_string()
    })
}

type Attrs = Vec<(&'static str, Py<PyAny>)>;

fn raise(class: &str, attrs: Attrs, message: String) -> PyErr {
    Python::attach(|py| {
        let made = (|| -> PyResult<PyErr> {
            let module = py.import("gloss._errors")?;
            let cls = module.getattr(class)?;
            let err = cls.call1((message.clone(),))?;
            for (k, v) in attrs {
                err.setattr(k, v)?;
            }
            Ok(PyErr::from_value(err))
        })();
        made.unwrap_or_else(|e| PyRuntimeError::new_err(format!("{message} ({e})")))
    })
}

fn os_error(class: &str, errno: i32, message: String, path: String) -> PyErr {
    Python::attach(|py| {
        let made = (|| -> PyResult<PyErr> {
            let cls = py.import("gloss._errors")?.getattr(class)?;
            let err = cls.call1((errno, message.clone(), path.clone()))?;
            err.setattr("path", path.clone())?;
            Ok(PyErr::from_value(err))
        })();
        made.unwrap_or_else(|e| PyRuntimeError::new_err(format!("{path}: {message} ({e})")))
    })
}

/// The Python exception for a library error.
pub fn to_py(e: gloss::Error) -> PyErr {
    use gloss::Error;
    let text = e.to_string();
    let obj = |v: Option<String>| -> Py<PyAny> {
        Python::attach(|py| v.into_pyobject(py).unwrap().into_any().unbind())
    };
    let int = |v: usize| -> Py<PyAny> {
        Python::attach(|py| {
            if v == 0 {
                py.None()
            } else {
                v.into_pyobject(py).unwrap().into_any().unbind()
            }
        })
    };
    match e {
        Error::Io { path, source } => {
            let path = path.display().to_string();
            let errno = source.raw_os_error().unwrap_or(match source.kind() {
                std::io::ErrorKind::NotFound => 2,
                _ => 5,
            });
            let message = source.to_string();
            if source.kind() == std::io::ErrorKind::NotFound {
                os_error("GlossFileNotFoundError", errno, message, path)
            } else {
                os_error("GlossOSError", errno, message, path)
            }
        }
        Error::Scene {
            file,
            line,
            column,
            message,
        } => {
            let key = message_key(&message);
            raise(
                "SceneError",
                vec![
                    ("path", obj(Some(file.display().to_string()))),
                    ("line", int(line)),
                    ("column", int(column)),
                    ("key", obj(key)),
                ],
                text,
            )
        }
        Error::Mesh { file, line, .. } => raise(
            "MeshError",
            vec![
                ("path", obj(Some(file.display().to_string()))),
                ("line", int(line)),
            ],
            text,
        ),
        Error::InvalidMesh { mesh, .. } => {
            raise("MeshError", vec![("mesh", obj(Some(mesh)))], text)
        }
        Error::Image { path, .. } => raise(
            "TextureError",
            vec![("path", obj(Some(path.display().to_string())))],
            text,
        ),
        Error::Invalid { what, .. } => {
            let class = if what.starts_with("texture")
                || what.starts_with("procedural")
                || what == "cube map"
                || what == "environment"
            {
                "TextureError"
            } else if what == "model" {
                // A model file alone that cannot be loaded: its mesh file.
                "MeshError"
            } else if what.starts_with("mesh") {
                "MeshError"
            } else {
                "ArgumentError"
            };
            raise(class, vec![("what", obj(Some(what.to_string())))], text)
        }
        Error::Limit(_) => raise("LimitError", vec![], text),
        Error::Cancelled => PyKeyboardInterrupt::new_err("the render was cancelled"),
        _ => raise("GlossError", vec![], text),
    }
}

/// A `MeshError` about an array the caller passed (`positions[3, 1] is NaN`).
pub fn array_error(class: &str, array: &str, message: String) -> PyErr {
    let value = Python::attach(|py| array.into_pyobject(py).unwrap().into_any().unbind());
    raise(class, vec![("array", value)], format!("{array}: {message}"))
}

/// An `ArgumentError` about the keyword or value `what` of a call.
pub fn argument_error(what: &str, message: String) -> PyErr {
    let value = Python::attach(|py| what.into_pyobject(py).unwrap().into_any().unbind());
    raise("ArgumentError", vec![("what", value)], message)
}

/// A `SceneError` met while checking one piece (a `Camera`, a `Light`, …)
/// on its own: the key is the piece's own, no file or line.
pub fn piece_error(what: &str, key: Option<String>, message: String) -> PyErr {
    let none = || Python::attach(|py| py.None());
    let key_obj = Python::attach(|py| key.clone().into_pyobject(py).unwrap().into_any().unbind());
    raise(
        "SceneError",
        vec![
            ("path", none()),
            ("line", none()),
            ("column", none()),
            ("key", key_obj),
        ],
        format!("{what}: {message}"),
    )
}
