//! `gloss.Mesh`: a mesh from NumPy arrays or a built-in shape, checked
//! element by element with errors naming the array and the index.

use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{array_error, guard};

/// A triangle mesh (positions, triangles, optional normals, uvs, tangents).
#[pyclass(name = "Mesh", module = "gloss._gloss", frozen)]
pub struct PyMesh {
    pub mesh: Arc<gloss::Mesh>,
}

/// Rows of an (n, k) float32 array, each value finite.
fn rows<const K: usize>(
    name: &str,
    a: &PyReadonlyArray2<'_, f32>,
    n: Option<usize>,
) -> PyResult<Vec<[f32; K]>> {
    let shape = a.shape();
    if shape[1] != K || n.is_some_and(|n| shape[0] != n) {
        let want = match n {
            Some(n) => format!("({n}, {K})"),
            None => format!("(n, {K})"),
        };
        return Err(array_error(
            "MeshError",
            name,
            format!("shape {:?} is not {want}", (shape[0], shape[1])),
        ));
    }
    let view = a.as_array();
    let mut out = Vec::with_capacity(shape[0]);
    for (i, row) in view.outer_iter().enumerate() {
        let mut r = [0.0f32; K];
        for (j, v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(array_error(
                    "MeshError",
                    name,
                    format!("[{i}, {j}] is {v}, not a finite number"),
                ));
            }
            r[j] = *v;
        }
        out.push(r);
    }
    Ok(out)
}

#[pymethods]
impl PyMesh {
    /// Checked by `gloss.Mesh` (python/gloss/_mesh.py), which converts the
    /// arrays to float32 and int64 first.
    #[new]
    #[pyo3(signature = (name, positions, faces, normals=None, uvs=None, tangents=None))]
    fn new(
        name: &str,
        positions: PyReadonlyArray2<'_, f32>,
        faces: PyReadonlyArray2<'_, i64>,
        normals: Option<PyReadonlyArray2<'_, f32>>,
        uvs: Option<PyReadonlyArray2<'_, f32>>,
        tangents: Option<PyReadonlyArray2<'_, f32>>,
    ) -> PyResult<PyMesh> {
        let positions: Vec<Vec3> = rows::<3>("positions", &positions, None)?
            .into_iter()
            .map(Vec3::from)
            .collect();
        let n = positions.len();
        if n > u32::MAX as usize {
            return Err(array_error(
                "LimitError",
                "positions",
                format!("{n} vertices; at most {}", u32::MAX),
            ));
        }
        let fshape = faces.shape();
        if fshape[1] != 3 {
            return Err(array_error(
                "MeshError",
                "faces",
                format!(
                    "shape {:?} is not (m, 3): one row of three vertex indices per triangle",
                    (fshape[0], fshape[1])
                ),
            ));
        }
        if fshape[0] > gloss::limit::MAX_TRIANGLES {
            return Err(array_error(
                "LimitError",
                "faces",
                format!(
                    "{} triangles; at most {}",
                    fshape[0],
                    gloss::limit::MAX_TRIANGLES
                ),
            ));
        }
        let mut triangles = Vec::with_capacity(fshape[0]);
        for (t, row) in faces.as_array().outer_iter().enumerate() {
            let mut tri = [0u32; 3];
            for (j, &i) in row.iter().enumerate() {
                if i < 0 || i as u64 >= n as u64 {
                    return Err(array_error(
                        "MeshError",
                        "faces",
                        format!(
                            "[{t}, {j}] = {i} is not a vertex index (0 to {}; {n} vertices)",
                            n as i64 - 1
                        ),
                    ));
                }
                tri[j] = i as u32;
            }
            triangles.push(tri);
        }
        let normals: Vec<Vec3> = match &normals {
            None => Vec::new(),
            Some(a) => {
                let mut out = Vec::with_capacity(n);
                for (i, v) in rows::<3>("normals", a, Some(n))?.into_iter().enumerate() {
                    let v = Vec3::from(v);
                    if v.length_squared() == 0.0 {
                        return Err(array_error(
                            "MeshError",
                            "normals",
                            format!("[{i}] is zero: a normal needs a direction"),
                        ));
                    }
                    out.push(v.normalize());
                }
                out
            }
        };
        let uvs: Vec<Vec2> = match &uvs {
            None => Vec::new(),
            Some(a) => rows::<2>("uvs", a, Some(n))?
                .into_iter()
                .map(Vec2::from)
                .collect(),
        };
        let tangents: Vec<Vec4> = match &tangents {
            None => Vec::new(),
            Some(a) => rows::<4>("tangents", a, Some(n))?
                .into_iter()
                .map(Vec4::from)
                .collect(),
        };
        let mesh = guard(|| {
            let mut parts =
                gloss::Mesh::from_triangles(name, positions, normals, uvs, triangles)?.into_parts();
            parts.tangents = tangents;
            gloss::Mesh::new(parts)
        })?;
        Ok(PyMesh {
            mesh: Arc::new(mesh),
        })
    }

    /// A built-in shape from an inline table, `{ shape = "torus", major = 2 }`.
    #[staticmethod]
    fn shape(spec: &str) -> PyResult<PyMesh> {
        let shape = guard(|| gloss::scene_file::parse_shape(spec))?;
        Ok(PyMesh {
            mesh: Arc::new(guard(|| Ok(shape.mesh()))?),
        })
    }

    /// The mesh of an OBJ file (its MTL materials are not kept here).
    #[staticmethod]
    fn load_obj(path: std::path::PathBuf) -> PyResult<(PyMesh, Vec<String>)> {
        let loaded = guard(|| gloss::obj::load(&path))?;
        Ok((
            PyMesh {
                mesh: Arc::new(loaded.mesh),
            },
            loaded.warnings,
        ))
    }

    #[getter]
    fn name(&self) -> String {
        self.mesh.name.clone()
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        rows_out(py, self.mesh.positions.iter().map(|v| v.to_array()))
    }

    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        rows_out(py, self.mesh.triangles.iter().copied())
    }

    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        (!self.mesh.normals.is_empty())
            .then(|| rows_out(py, self.mesh.normals.iter().map(|v| v.to_array())))
    }

    #[getter]
    fn uvs<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        (!self.mesh.uvs.is_empty())
            .then(|| rows_out(py, self.mesh.uvs.iter().map(|v| v.to_array())))
    }

    #[getter]
    fn tangents<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        (!self.mesh.tangents.is_empty())
            .then(|| rows_out(py, self.mesh.tangents.iter().map(|v| v.to_array())))
    }

    /// Triangle → polygon index (constant shading lights each polygon once).
    #[getter]
    fn polygon_of_triangle<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<u32>> {
        numpy::PyArray1::from_slice(py, &self.mesh.triangle_polygon)
    }

    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.positions.len()
    }

    #[getter]
    fn triangle_count(&self) -> usize {
        self.mesh.triangles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "gloss.Mesh('{}', {} vertices, {} triangles{}{})",
            self.mesh.name,
            self.mesh.positions.len(),
            self.mesh.triangles.len(),
            if self.mesh.normals.is_empty() {
                ""
            } else {
                ", normals"
            },
            if self.mesh.uvs.is_empty() {
                ""
            } else {
                ", uvs"
            },
        )
    }
}

/// An (n, K) array from rows.
fn rows_out<'py, T: numpy::Element + Copy, const K: usize>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [T; K]>,
) -> Bound<'py, PyArray2<T>> {
    let n = rows.len();
    let flat: Vec<T> = rows.flat_map(|r| r.into_iter()).collect();
    numpy::PyArray1::from_vec(py, flat)
        .reshape([n, K])
        .expect("n·K elements reshape to (n, K)")
}
