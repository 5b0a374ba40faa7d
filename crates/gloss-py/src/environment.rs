//! `gloss._gloss.NativeEnvironment`: an environment made from textures the
//! caller made from arrays (docs/python.md, "Environments from arrays"),
//! by the library's own constructors: six faces, a cross, or one
//! latitude-longitude or cylinder image.

use std::sync::Arc;

use gloss::{CubeMap, Environment};
use pyo3::prelude::*;

use crate::errors::{array_error, guard};
use crate::texture::PyTexture;

/// An environment ready for a scene's background or a reflection.
#[pyclass(name = "NativeEnvironment", module = "gloss._gloss", frozen)]
pub struct PyEnvironment {
    pub environment: Arc<Environment>,
}

#[pymethods]
impl PyEnvironment {
    /// `kind` is "cube" (six faces, +x −x +y −y +z −z), "cross", "sphere"
    /// or "cylinder" (one texture each).
    #[staticmethod]
    fn from_textures(kind: &str, textures: Vec<PyRef<'_, PyTexture>>) -> PyResult<PyEnvironment> {
        let want = if kind == "cube" { 6 } else { 1 };
        if textures.len() != want {
            return Err(array_error(
                "TextureError",
                kind,
                format!("{} arrays given, {want} needed", textures.len()),
            ));
        }
        let one = || (*textures[0].texture).clone();
        let environment = match kind {
            "cube" => {
                let faces: [gloss::Texture; 6] =
                    std::array::from_fn(|k| (*textures[k].texture).clone());
                Environment::Cube(guard(|| CubeMap::new(faces))?)
            }
            "cross" => Environment::Cube(guard(|| CubeMap::from_cross(&textures[0].texture))?),
            "sphere" => Environment::Sphere(one()),
            "cylinder" => Environment::Cylinder(one()),
            other => {
                return Err(array_error(
                    "TextureError",
                    "kind",
                    format!("'{other}' is not cube, cross, sphere or cylinder"),
                ))
            }
        };
        Ok(PyEnvironment {
            environment: Arc::new(environment),
        })
    }

    /// "cube", "sphere" or "cylinder" (a cross is cut into a cube).
    #[getter]
    fn kind(&self) -> &'static str {
        match &*self.environment {
            Environment::Cube(_) => "cube",
            Environment::Sphere(_) => "sphere",
            Environment::Cylinder(_) => "cylinder",
        }
    }
}
