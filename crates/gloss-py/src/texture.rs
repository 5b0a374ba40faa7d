//! `gloss._gloss.Texture`: texels with their mip chain, from an array, an
//! image file or a texture table of the scene-file schema.

use std::path::Path;
use std::sync::Arc;

use numpy::{PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{array_error, guard};
use crate::scene::stub;

/// Texels and their mip chain (linear RGBA f32).
#[pyclass(name = "NativeTexture", module = "gloss._gloss", frozen)]
pub struct PyTexture {
    pub texture: Arc<gloss::Texture>,
}

fn shape3(a: &[usize], name: &str) -> PyResult<(u32, u32)> {
    if a[2] != 4 {
        return Err(array_error(
            "TextureError",
            name,
            format!("shape {a:?} is not (height, width, 4)"),
        ));
    }
    let side = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
    Ok((side(a[1]), side(a[0])))
}

/// "srgb" or "linear".
fn color_space_named(name: &str) -> PyResult<gloss::ColorSpace> {
    match name {
        "srgb" => Ok(gloss::ColorSpace::Srgb),
        "linear" => Ok(gloss::ColorSpace::Linear),
        other => Err(array_error(
            "TextureError",
            "color_space",
            format!("'{other}' is not \"srgb\" or \"linear\""),
        )),
    }
}

#[pymethods]
impl PyTexture {
    /// From an (H, W, 4) uint8 array: colour decoded as `color_space`
    /// ("srgb" or "linear"), alpha linear.
    #[staticmethod]
    fn from_u8(array: PyReadonlyArray3<'_, u8>, color_space: &str) -> PyResult<PyTexture> {
        let (w, h) = shape3(array.shape(), "array")?;
        let space = color_space_named(color_space)?;
        let data: Vec<u8> = array.as_array().iter().copied().collect();
        let t = guard(|| gloss::Texture::from_rgba8(w, h, &data, space))?;
        Ok(PyTexture {
            texture: Arc::new(t),
        })
    }

    /// From an (H, W, 4) float32 array of linear values, each finite.
    #[staticmethod]
    fn from_f32(array: PyReadonlyArray3<'_, f32>) -> PyResult<PyTexture> {
        let (w, h) = shape3(array.shape(), "array")?;
        let view = array.as_array();
        let mut data = Vec::with_capacity(view.len());
        for ((i, j, c), v) in view.indexed_iter() {
            if !v.is_finite() {
                return Err(array_error(
                    "TextureError",
                    "array",
                    format!("[{i}, {j}, {c}] is {v}, not a finite number"),
                ));
            }
            data.push(*v);
        }
        let t = guard(|| gloss::Texture::from_rgba_f32(w, h, &data))?;
        Ok(PyTexture {
            texture: Arc::new(t),
        })
    }

    /// The texture a `texture` table describes (JSON text), made as a scene
    /// makes it: an image file read in its colour space, or a procedural
    /// pattern rendered at its size.
    #[staticmethod]
    fn from_table(table_json: &str) -> PyResult<PyTexture> {
        let text = format!(
            r#"{{"objects": [{{"mesh": {{"shape": "plane"}}, "texture": {table_json}}}]}}"#
        );
        let desc = stub("Texture", "objects[0].texture", &text)?;
        let loaded = guard(|| desc.build())?;
        let texture = loaded.scene.objects[0].materials[0]
            .diffuse_map
            .as_ref()
            .map(|m| m.texture.clone())
            .ok_or_else(|| crate::errors::internal("a texture table made no texture"))?;
        Ok(PyTexture { texture })
    }

    /// An image file in `color_space`, under the default limits.
    #[staticmethod]
    fn load(path: &str, color_space: &str) -> PyResult<PyTexture> {
        let space = color_space_named(color_space)?;
        let t = guard(|| gloss::image::load(Path::new(path), space, &gloss::Limits::default()))?;
        Ok(PyTexture {
            texture: Arc::new(t),
        })
    }

    #[getter]
    fn width(&self) -> u32 {
        self.texture.width()
    }

    #[getter]
    fn height(&self) -> u32 {
        self.texture.height()
    }

    /// Number of mip levels, down to 1×1.
    #[getter]
    fn levels(&self) -> usize {
        self.texture.levels()
    }

    /// Level `k` as an (h, w, 4) float32 array of linear texels (a copy).
    fn level<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let level = self.texture.level(k).ok_or_else(|| {
            array_error(
                "TextureError",
                "level",
                format!("{k} is past the last level ({})", self.texture.levels() - 1),
            )
        })?;
        let (w, h) = (level.width() as usize, level.height() as usize);
        let flat: Vec<f32> = level.texels().as_flattened().to_vec();
        Ok(numpy::PyArray1::from_vec(py, flat)
            .reshape([h, w, 4])
            .expect("h·w·4 texels"))
    }

    fn __repr__(&self) -> String {
        format!(
            "gloss.Texture({}x{}, {} levels)",
            self.texture.width(),
            self.texture.height(),
            self.texture.levels()
        )
    }
}
