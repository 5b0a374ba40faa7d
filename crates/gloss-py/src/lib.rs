//! The native module of the `gloss` Python package (`gloss._gloss`).
//!
//! It binds the library's public API and nothing else: scenes are made by
//! the library's scene-file loader, frames by its renderer. The Python
//! classes users see (`gloss.Scene`, `gloss.Camera`, …) live in
//! `python/gloss/` and turn keyword arguments into scene-file tables;
//! docs/python.md is their reference.

use pyo3::prelude::*;

mod batch;
mod environment;
mod errors;
mod frame;
mod keywords;
mod mesh;
mod passes;
mod scene;
mod texture;

#[pymodule]
fn _gloss(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<texture::PyTexture>()?;
    m.add_class::<environment::PyEnvironment>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<frame::PyFrame>()?;
    m.add_function(wrap_pyfunction!(frame::render, m)?)?;
    m.add_function(wrap_pyfunction!(passes::passes, m)?)?;
    m.add_function(wrap_pyfunction!(scene::validate, m)?)?;
    m.add_class::<batch::PyBatchPlan>()?;
    m.add_function(wrap_pyfunction!(batch::batch_run_local, m)?)?;
    m.add_function(wrap_pyfunction!(batch::batch_render, m)?)?;
    m.add("PROCEDURALS", gloss::procedural::NAMES.to_vec())?;
    let filters: Vec<&str> = gloss::scene_file::FILTERS.iter().map(|f| f.0).collect();
    m.add("FILTERS", filters)?;
    let passes: Vec<&str> = gloss::PassKind::ALL.iter().map(|p| p.name()).collect();
    m.add("PASSES", passes)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
