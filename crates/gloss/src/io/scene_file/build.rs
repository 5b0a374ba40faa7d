//! Building a [`Scene`] from a checked [`SceneDescription`]: each mesh
//! loaded once, glTF entries expanded into their primitives, materials per
//! slot with the object's maps, alpha and warnings (the module contract in
//! `mod.rs`, "Materials", "Textures" and "glTF").

use std::collections::HashMap;

use super::budget;
use super::mtl::*;
use super::textures::*;
use super::*;

impl SceneDescription {
    /// Loads every mesh with [`load_mesh`] and assembles the [`Scene`].
    pub fn build(self) -> Result<LoadedScene> {
        self.build_in(&Disk)
    }

    /// As [`SceneDescription::build`], with every file read through `files`.
    pub fn build_in(self, files: &dyn Resolver) -> Result<LoadedScene> {
        self.build_with_in(files, |s| load_mesh_in(files, s))
    }

    /// As [`SceneDescription::build_with_in`], reading textures, glTF files
    /// and environments from the disk.
    pub fn build_with(
        self,
        loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
    ) -> Result<LoadedScene> {
        self.build_with_in(&Disk, loader)
    }

    /// As [`SceneDescription::build_in`], with `loader` making each mesh. Each
    /// distinct source is loaded once; objects that share a source and normal
    /// options share one mesh. A loader error is reported at the object's
    /// `mesh` key, with the loader's own message (and its file:line) inside.
    ///
    /// Textures: each distinct image file (in one colour space) and each
    /// distinct procedural texture is made once and shared. A `texture` that
    /// fails to load is an error at its key; an MTL map that fails (missing
    /// file, undecodable, over the limits, a mesh without uvs) is a warning
    /// and the map is dropped.
    pub fn build_with_in(
        self,
        files: &dyn Resolver,
        loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
    ) -> Result<LoadedScene> {
        self.build_parts(files, loader, LoadErrors::AtKey)
    }

    /// As [`SceneDescription::build_in`] for a model file shown alone
    /// (`scene_file::load_model`): the scene around it is a template the
    /// user never wrote, so the mesh loader's own error (with the model's
    /// file and line) is returned as it is, not wrapped at a template key.
    pub(crate) fn build_model_in(self, files: &dyn Resolver) -> Result<LoadedScene> {
        self.build_parts(files, |s| load_mesh_in(files, s), LoadErrors::AsTheyAre)
    }

    fn build_parts(
        self,
        files: &dyn Resolver,
        mut loader: impl FnMut(&MeshSource) -> Result<(Mesh, Vec<String>)>,
        load_errors: LoadErrors,
    ) -> Result<LoadedScene> {
        // A loader's error: at the object's `mesh` key, or as it is.
        let at_key = |at: &Location, doing: &str, e: Error| match load_errors {
            LoadErrors::AtKey => at.error(format!("{doing}: {e}")),
            LoadErrors::AsTheyAre => e,
        };
        let mut warnings = Vec::new();
        // Each looked up by key, so that a scene of n objects builds in
        // time linear in n however many of its meshes differ
        // (docs/robustness.md, "Load time").
        let mut raw: HashMap<String, Arc<Mesh>> = HashMap::new();
        let mut done: HashMap<String, Arc<Mesh>> = HashMap::new();
        let mut gltfs: HashMap<PathBuf, Arc<Vec<Object>>> = HashMap::new();
        // The memory budget, counted before each allocation it covers
        // (docs/robustness.md, "Budgets").
        let mut budget = Budget::new(self.memory_limit);
        super::budget::charge_description(&self, &mut budget)?;
        let mut triangles = 0u64;
        let mut textures = TextureCache::new(files, self.texture_limits, budget);
        let mut envs = EnvCache::new(files);
        let mut settings = self.settings;
        if let Some(e) = &self.environment {
            settings.environment = Some(envs.get(e, &self.texture_limits, &mut textures.budget)?);
        }
        let mut objects = Vec::with_capacity(self.objects.len());
        let mut sources = Vec::with_capacity(self.objects.len());
        for (index, d) in self.objects.into_iter().enumerate() {
            let at = &d.mesh_location;
            let overrides = MapOverrides {
                diffuse: d.texture.is_some(),
                specular: d.specular_texture.is_some(),
                bump: d.bump.is_some(),
                normal: d.normal_map.is_some(),
            };
            let parts: Vec<Object> = match &d.mesh {
                MeshSource::Gltf(path) => {
                    let loaded = match gltfs.get(path) {
                        Some(g) => g.clone(),
                        None => {
                            // The file's own bytes, decoded to f64 and kept as
                            // meshes: at most 8 times its size before its buffers.
                            let estimate = files.size(path).unwrap_or(0).saturating_mul(8);
                            textures
                                .budget
                                .charge(estimate, "reading the glTF file (8 bytes a byte of it)")
                                .map_err(|e| budget::at(Some(at), e))?;
                            let mut limits = self.texture_limits;
                            limits.memory_left = Some(textures.budget.left());
                            let g = gltf::load_in(files, path, &limits)
                                .map_err(|e| at_key(at, "cannot load the glTF file", e))?;
                            textures.budget.refund(estimate);
                            let mut seen = std::collections::HashSet::new();
                            let kept: u64 = g
                                .objects
                                .iter()
                                .filter(|o| seen.insert(Arc::as_ptr(&o.mesh)))
                                .map(|o| budget::loaded_mesh_bytes(&o.mesh))
                                .sum();
                            textures
                                .budget
                                .charge(kept, "the glTF file's meshes")
                                .map_err(|e| budget::at(Some(at), e))?;
                            warnings.extend(g.warnings.iter().map(|w| format!("{}: {w}", at.key)));
                            if g.objects.is_empty() {
                                warnings.push(format!(
                                    "{}: the glTF file has no triangles to draw",
                                    at.key
                                ));
                            }
                            let g = Arc::new(g.objects);
                            gltfs.insert(path.clone(), g.clone());
                            g
                        }
                    };
                    loaded.iter().map(|g| gltf_part(&d, g, &mut done)).collect()
                }
                MeshSource::File(_) | MeshSource::Shape(_) | MeshSource::Mesh(_) => {
                    let key = source_key(&d.mesh);
                    let found = match &d.mesh {
                        // The caller's mesh is its own loaded form.
                        MeshSource::Mesh(m) => Some(m.clone()),
                        _ => raw.get(&key).cloned(),
                    };
                    // A shape's counts are known before it is built.
                    let counts = match &d.mesh {
                        MeshSource::Shape(shape) => Some(shape.counts()),
                        _ => None,
                    };
                    if let Some((v, t, _)) = counts {
                        let shape = (v, t);
                        budget::charge_drawing(
                            &mut textures.budget,
                            &mut triangles,
                            shape,
                            "the shape's",
                            at,
                        )?;
                    }
                    let source_mesh = match found {
                        Some(m) => m,
                        None => {
                            let estimate = match (&d.mesh, counts) {
                                (_, Some((v, t, p))) => budget::mesh_bytes(v, t, p),
                                (MeshSource::File(path), _) => files
                                    .size(path)
                                    .unwrap_or(0)
                                    .saturating_mul(budget::OBJ_FILE_FACTOR),
                                _ => 0,
                            };
                            textures
                                .budget
                                .charge(
                                    estimate,
                                    match counts {
                                        Some((v, t, _)) => format!(
                                            "making the shape's {t} triangles and {v} vertices"
                                        ),
                                        None => "reading the mesh file (24 bytes a byte of it)"
                                            .to_string(),
                                    },
                                )
                                .map_err(|e| budget::at(Some(at), e))?;
                            let (mesh, w) = loader(&d.mesh)
                                .map_err(|e| at_key(at, "cannot load the mesh", e))?;
                            if counts.is_none() {
                                // The file's estimate, replaced by the mesh it made.
                                textures.budget.refund(estimate);
                                textures
                                    .budget
                                    .charge(budget::loaded_mesh_bytes(&mesh) * 3, "the mesh")
                                    .map_err(|e| budget::at(Some(at), e))?;
                            }
                            mesh.validate()
                                .map_err(|e| at_key(at, "cannot use the mesh", e))?;
                            warnings.extend(w.into_iter().map(|w| format!("{}: {w}", at.key)));
                            let mesh = Arc::new(mesh);
                            raw.insert(key.clone(), mesh.clone());
                            mesh
                        }
                    };
                    let done_key = format!("{key} {:?}", d.normals);
                    let mesh = match done.get(&done_key) {
                        Some(m) => m.clone(),
                        None => {
                            let m = Arc::new(normals::apply(&source_mesh, d.normals));
                            done.insert(done_key, m.clone());
                            m
                        }
                    };
                    if counts.is_none() {
                        let made = (mesh.positions.len() as u64, mesh.triangles.len() as u64);
                        budget::charge_drawing(
                            &mut textures.budget,
                            &mut triangles,
                            made,
                            "its",
                            at,
                        )?;
                    }
                    let materials = materials_for(
                        &mesh,
                        d.material.as_ref(),
                        at,
                        &mut warnings,
                        &mut textures,
                        overrides,
                    )?;
                    vec![Object {
                        name: d.name.clone(),
                        mesh,
                        world_from_object: d.world_from_object,
                        materials,
                        shading: d.shading,
                        cull: d.cull,
                        interpolation: d.interpolation,
                    }]
                }
            };
            for mut o in parts {
                if matches!(d.mesh, MeshSource::Gltf(_)) {
                    let (v, t) = (o.mesh.positions.len() as u64, o.mesh.triangles.len() as u64);
                    budget::count_triangles(&mut triangles, t, at)?;
                    textures
                        .budget
                        .charge(
                            budget::frame_bytes(v, t),
                            format_args!("drawing its {t} triangles ({v} vertices)"),
                        )
                        .map_err(|e| budget::at(Some(at), e))?;
                }
                apply_maps(&d, &mut o, &mut textures, &mut envs, &self.texture_limits)?;
                apply_alpha(&d, &mut o, &mut warnings);
                warn_unused_maps(&d, &o, &mut warnings);
                objects.push(o);
                sources.push(index);
            }
        }
        let scene = Scene {
            settings,
            camera: self.camera,
            lights: self.lights,
            objects,
        };
        Ok(LoadedScene {
            scene,
            warnings,
            sources,
        })
    }
}

/// One object of a glTF file under the scene object `d`: placed by `d`'s
/// transform, with `d`'s shading, cull, interpolation, normals and
/// material where the file gives them (a `material` replaces every slot,
/// maps included, as it replaces an MTL material).
fn gltf_part(d: &ObjectDescription, g: &Object, done: &mut HashMap<String, Arc<Mesh>>) -> Object {
    let mut o = g.clone();
    o.name = if g.name.is_empty() {
        d.name.clone()
    } else {
        format!("{}/{}", d.name, g.name)
    };
    o.world_from_object = d.world_from_object * g.world_from_object;
    if d.given.shading {
        o.shading = d.shading;
    }
    if d.given.cull {
        o.cull = d.cull;
    }
    if d.given.interpolation {
        o.interpolation = d.interpolation;
    }
    if d.given.normals {
        // Keyed by the mesh's address: instances of one glTF mesh share it.
        let key = format!(
            "glTF {:?}#{:p} {:?}",
            d.mesh_location.key,
            Arc::as_ptr(&g.mesh),
            d.normals
        );
        o.mesh = match done.get(&key) {
            Some(m) => m.clone(),
            None => {
                let mut m = normals::apply(&g.mesh, d.normals);
                m.parts_mut().tangents.clear();
                let m = Arc::new(m);
                done.insert(key, m.clone());
                m
            }
        };
    }
    if let Some(m) = &d.material {
        o.materials = vec![m.clone(); o.materials.len().max(1)];
    }
    o
}

/// The key of a mesh source in the build's maps: its `Debug` text, which
/// is one text exactly when two sources are equal ([`MeshSource`]'s `==`),
/// since an `f32` prints as the shortest text that reads back to its bits
/// (only `-0` and `0` differ, which loses sharing, not correctness); a
/// caller's mesh by its address.
pub(super) fn source_key(s: &MeshSource) -> String {
    match s {
        MeshSource::Mesh(m) => format!("Mesh@{:p}", Arc::as_ptr(m)),
        other => format!("{other:?}"),
    }
}

/// The object's `alpha_mode` for every material slot of `o`; without one,
/// a warning for each translucent material drawn opaque.
fn apply_alpha(d: &ObjectDescription, o: &mut Object, warnings: &mut Vec<String>) {
    if let Some(mode) = d.alpha_mode {
        for m in &mut o.materials {
            m.alpha_mode = mode;
        }
        return;
    }
    for m in &o.materials {
        if m.alpha < 1.0 && m.alpha_mode == AlphaMode::Opaque {
            warnings.push(format!(
                "{}: material \"{}\" is translucent (alpha {}) but drawn opaque: alpha_mode = \"blend\" \
                 on the object draws it translucent, \"mask\" cuts it out",
                d.mesh_location.key, m.name, m.alpha
            ));
        }
    }
    // A glTF file says OPAQUE itself (its alpha then means nothing); an
    // OBJ's or a shape's opaque texture with transparent texels is most
    // likely a cut-out the user expects to see (issue 13 §2).
    if matches!(d.mesh, MeshSource::Gltf(_)) {
        return;
    }
    let mut seen: Vec<*const crate::texture::Texture> = Vec::new();
    for m in o
        .materials
        .iter()
        .filter(|m| m.alpha_mode == AlphaMode::Opaque)
    {
        let Some(map) = &m.diffuse_map else { continue };
        let t = Arc::as_ptr(&map.texture);
        if seen.contains(&t) {
            continue;
        }
        seen.push(t);
        let transparent = map
            .texture
            .level(0)
            .is_some_and(|l| l.texels().iter().any(|c| c[3] < 1.0));
        if transparent {
            warnings.push(format!(
                "{}: the diffuse texture of material \"{}\" has transparent texels, but the object \
                 is drawn opaque, so its alpha is ignored: alpha_mode = \"mask\" cuts it out, \
                 \"blend\" draws it translucent",
                d.mesh_location.key, m.name
            ));
        }
    }
}

/// The object's own `texture`, `specular_texture`, `bump`, `normal_map`
/// and `reflection` keys, given to every material slot of `o`.
fn apply_maps(
    d: &ObjectDescription,
    o: &mut Object,
    textures: &mut TextureCache,
    envs: &mut EnvCache,
    limits: &Limits,
) -> Result<()> {
    let mesh = o.mesh.clone();
    if let Some(t) = &d.texture {
        let map = textures.map(t, &mesh)?;
        for m in &mut o.materials {
            m.diffuse_map = Some(map.clone());
        }
    }
    if let Some(t) = &d.specular_texture {
        let map = textures.map(t, &mesh)?;
        for m in &mut o.materials {
            m.specular_map = Some(map.clone());
        }
    }
    if let Some(b) = &d.bump {
        let bump = BumpMap {
            map: textures.map(&b.texture, &mesh)?,
            strength: b.strength,
            space: b.space,
        };
        for m in &mut o.materials {
            m.bump = Some(bump.clone());
        }
    }
    if let Some(n) = &d.normal_map {
        if mesh.uvs.is_empty() && n.texture.mapping == MappingDescription::Uv {
            return Err(n.texture.location.error(format!(
                "mesh '{}' has no texture coordinates (uvs), which a normal map needs for its \
                 tangent frame; give the normal map a mapping, e.g. mapping = {{ surface = \"sphere\" }}",
                mesh.name
            )));
        }
        let normal = NormalMap {
            map: textures.map(&n.texture, &mesh)?,
            scale: n.scale,
        };
        for m in &mut o.materials {
            m.normal_map = Some(normal.clone());
        }
    }
    if let Some(r) = &d.reflection {
        let source = match &r.source {
            EnvSourceDescription::Map(e) => {
                EnvSource::Map(envs.get(e, limits, &mut textures.budget)?)
            }
            EnvSourceDescription::Scene { face_size } => EnvSource::Scene {
                face_size: *face_size,
            },
        };
        let reflection = Reflection {
            source,
            sampler: r.sampler,
            reflectivity: r.reflectivity,
            combine: r.combine,
        };
        for m in &mut o.materials {
            m.reflection = Some(reflection.clone());
        }
    }
    Ok(())
}

/// Bump and normal maps act in Phong shading only (ARCHITECTURE.md): an
/// object shaded otherwise that has one gets a warning saying so.
fn warn_unused_maps(d: &ObjectDescription, o: &Object, warnings: &mut Vec<String>) {
    if o.shading == Shading::Phong {
        return;
    }
    let mode = words::word(words::SHADINGS, o.shading);
    let object = d
        .mesh_location
        .key
        .strip_suffix(".mesh")
        .unwrap_or(&d.mesh_location.key);
    let has = |f: fn(&Material) -> bool| o.materials.iter().any(f);
    for (what, key, present) in [
        ("bump map", "bump", has(|m| m.bump.is_some())),
        ("normal map", "normal_map", has(|m| m.normal_map.is_some())),
    ] {
        if !present {
            continue;
        }
        let given = match key {
            "bump" => d.bump.is_some(),
            _ => d.normal_map.is_some(),
        };
        let at = if given {
            format!("{object}.{key}")
        } else {
            format!("{object}.mesh")
        };
        warnings.push(format!(
            "{at}: the {what} of '{}' has no effect: bump and normal maps act in Phong shading \
             only, and this object is shaded {mode}",
            o.name
        ));
    }
}
