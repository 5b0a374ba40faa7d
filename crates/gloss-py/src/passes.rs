//! `gloss.passes`: the library's diagnostic passes (docs/passes.md) as
//! NumPy arrays, computed with the GIL released.

use std::sync::Arc;

use numpy::{PyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{argument_error, internal, panic_message, to_py};
use crate::keywords;
use crate::scene::PyScene;

/// The passes named `names` of `scene` (sized by `width`/`height` when
/// given, JSON text as `gloss.render`'s): a dict from each name to a
/// float32 array of shape (height, width, 4), the pass's values.
#[pyfunction]
#[pyo3(signature = (scene, names, width=None, height=None, threads=None))]
pub fn passes<'py>(
    py: Python<'py>,
    scene: &PyScene,
    names: Vec<String>,
    width: Option<&str>,
    height: Option<&str>,
    threads: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    const F: &str = "passes";
    let kinds = names
        .iter()
        .map(|n| {
            gloss::PassKind::from_name(n).ok_or_else(|| {
                let all: Vec<&str> = gloss::PassKind::ALL.iter().map(|k| k.name()).collect();
                argument_error(
                    "passes",
                    format!("{F}: unknown pass '{n}' (one of {})", all.join(", ")),
                )
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut s = (*scene.scene).clone();
    if let Some(w) = width {
        s.settings.width = keywords::side(F, "width", w)?;
    }
    if let Some(h) = height {
        s.settings.height = keywords::side(F, "height", h)?;
    }
    let threads = match threads {
        Some(t) => keywords::threads(F, t)?,
        None => s.settings.threads,
    };
    let s = Arc::new(s);
    let outcome = py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            gloss::Renderer::new(threads)?.passes(&s, &kinds)
        }))
    });
    let images = match outcome {
        Ok(Ok(images)) => images,
        Ok(Err(e)) => return Err(to_py(e)),
        Err(panic) => return Err(internal(&panic_message(&panic))),
    };
    let out = PyDict::new(py);
    for image in images {
        let (w, h) = (
            image.values.width() as usize,
            image.values.height() as usize,
        );
        let flat: Vec<f32> = image.values.color.iter().flatten().copied().collect();
        let array = PyArray::from_vec(py, flat)
            .reshape([h, w, 4])
            .map_err(|e| internal(&format!("pass layout: {e}")))?;
        out.set_item(image.kind.name(), array)?;
    }
    Ok(out)
}
