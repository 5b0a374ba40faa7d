//! The textures and environments of one scene build, each made once and
//! shared ([`TextureCache`], [`EnvCache`]), and a `texture` key's
//! coordinates on its mesh.

use std::collections::HashMap;

use super::*;

/// What makes two environment tables the same environment: the layout,
/// the file (or the six named faces) and the colour space; or the
/// procedural pattern and its size.
pub(super) type EnvKey = (
    EnvKind,
    PathBuf,
    Option<Vec<PathBuf>>,
    ColorSpace,
    Option<ProceduralEnvironment>,
);

/// The environments of one scene build, each loaded once and shared.
pub(super) struct EnvCache<'a> {
    pub(super) files: &'a dyn Resolver,
    /// By the `Debug` text of their [`EnvKey`] (as the build keys meshes:
    /// `build::source_key`), so that n environments load in time linear in n.
    pub(super) loaded: HashMap<String, Arc<Environment>>,
}

impl<'a> EnvCache<'a> {
    pub(super) fn new(files: &'a dyn Resolver) -> EnvCache<'a> {
        EnvCache {
            files,
            loaded: HashMap::new(),
        }
    }

    /// The environment of `e`, loaded once (under `limits`); errors name
    /// its path's key.
    pub(super) fn get(
        &mut self,
        e: &EnvDescription,
        limits: &Limits,
        budget: &mut Budget,
    ) -> Result<Arc<Environment>> {
        if let Some(GivenEnvironment(env)) = &e.given {
            return Ok(env.clone());
        }
        let key: EnvKey = match e.procedural {
            // No file: the pattern and its size are the whole identity.
            Some(p) => (e.kind, PathBuf::new(), None, e.color_space, Some(p)),
            None => (
                e.kind,
                self.files.identity(&e.path),
                e.faces
                    .as_ref()
                    .map(|f| f.iter().map(|p| self.files.identity(p)).collect::<Vec<_>>()),
                e.color_space,
                None,
            ),
        };
        let key = format!("{key:?}");
        if let Some(env) = self.loaded.get(&key) {
            return Ok(env.clone());
        }
        let mut limits = *limits;
        limits.memory_left = Some(budget.left());
        if let Some(p) = &e.procedural {
            let peak = crate::limits::image_peak_bytes(p.width, p.height, 0);
            if peak > budget.left() {
                budget
                    .charge(peak, format_args!("a {}x{} environment", p.width, p.height))
                    .map_err(|err| e.location.error(err))?;
            }
        }
        let env = load_environment(self.files, e, &limits).map_err(|err| {
            let verb = if e.kind == EnvKind::Procedural {
                "make"
            } else {
                "load"
            };
            e.location
                .error(format!("cannot {verb} the environment: {err}"))
        })?;
        let bytes = match &env {
            Environment::Cube(c) => 6 * crate::limits::texture_bytes(c.size(), c.size()),
            Environment::Sphere(t) | Environment::Cylinder(t) => {
                crate::limits::texture_bytes(t.width(), t.height())
            }
        };
        budget
            .charge(bytes, "the environment")
            .map_err(|err| e.location.error(err))?;
        let env = Arc::new(env);
        self.loaded.insert(key, env.clone());
        Ok(env)
    }
}

/// Loads one environment table's image(s), or renders its pattern as a
/// latitude-longitude image (under `limits`, as a procedural texture is).
pub(super) fn load_environment(
    files: &dyn Resolver,
    e: &EnvDescription,
    limits: &Limits,
) -> Result<Environment> {
    let one = |path: &Path| image::load_in(files, path, e.color_space, limits);
    Ok(match e.kind {
        EnvKind::Cube => Environment::Cube(match &e.faces {
            Some(faces) => env::load_cube_files_in(files, faces, &e.path, e.color_space, limits)?,
            None => env::load_cube_faces_in(files, &e.path, e.color_space, limits)?,
        }),
        EnvKind::Cross => Environment::Cube(CubeMap::from_cross(&one(&e.path)?)?),
        EnvKind::Sphere => Environment::Sphere(one(&e.path)?),
        EnvKind::Cylinder => Environment::Cylinder(one(&e.path)?),
        EnvKind::Procedural => {
            let Some(p) = &e.procedural else {
                return Err(Error::Invalid {
                    what: "environment",
                    message: "a procedural environment without its pattern".into(),
                });
            };
            limits.check_made(p.pattern.name(), p.width, p.height)?;
            Environment::Sphere(p.pattern.to_texture(p.width, p.height)?)
        }
    })
}

/// The textures of one scene build: each image file (per colour space) and
/// each procedural texture is made once, then shared through its `Arc`.
pub(super) struct TextureCache<'a> {
    pub(super) files: &'a dyn Resolver,
    pub(super) limits: Limits,
    /// The scene's memory budget, which every texture is counted against
    /// before it is made (and, from the build, every mesh).
    pub(super) budget: Budget,
    pub(super) images: HashMap<(PathBuf, ColorSpace), Arc<Texture>>,
    /// By the `Debug` text of (pattern, width, height), as the
    /// environments are keyed.
    pub(super) procedurals: HashMap<String, Arc<Texture>>,
}

impl<'a> TextureCache<'a> {
    pub(super) fn new(files: &'a dyn Resolver, limits: Limits, budget: Budget) -> TextureCache<'a> {
        TextureCache {
            files,
            limits,
            budget,
            images: HashMap::new(),
            procedurals: HashMap::new(),
        }
    }

    /// The image at `path`, loaded once. Two spellings of one file (`./a.png`
    /// and `a.png`) are one entry: the key is the resolver's identity of the
    /// file (on disk, the canonical path).
    pub(super) fn image(&mut self, path: &Path, space: ColorSpace) -> Result<Arc<Texture>> {
        let key = (self.files.identity(path), space);
        if let Some(t) = self.images.get(&key) {
            return Ok(t.clone());
        }
        let limits = Limits {
            memory_left: Some(self.budget.left()),
            ..self.limits
        };
        let t = Arc::new(image::load_in(self.files, path, space, &limits)?);
        self.budget.charge(
            crate::limits::texture_bytes(t.width(), t.height()),
            format_args!("the {}x{} texture", t.width(), t.height()),
        )?;
        self.images.insert(key, t.clone());
        Ok(t)
    }

    /// The pattern rendered at `w` × `h`, made once; the scene's limits
    /// bound it as they bound a decoded image.
    pub(super) fn procedural(&mut self, p: &Procedural, w: u32, h: u32) -> Result<Arc<Texture>> {
        let key = format!("{:?}", (p, w, h));
        if let Some(t) = self.procedurals.get(&key) {
            return Ok(t.clone());
        }
        self.limits.check_made(p.name(), w, h)?;
        // Made as linear texels, then kept as a chain.
        let peak = crate::limits::image_peak_bytes(w, h, 0);
        if peak > self.budget.left() {
            self.budget
                .charge(peak, format_args!("a {w}x{h} {} texture", p.name()))?;
        }
        self.budget.charge(
            crate::limits::texture_bytes(w, h),
            format_args!("a {w}x{h} {} texture", p.name()),
        )?;
        let t = Arc::new(p.to_texture(w, h)?);
        self.procedurals.insert(key, t.clone());
        Ok(t)
    }

    /// The [`TextureMap`] of a `texture` key on `mesh`; errors name the key.
    pub(super) fn map(&mut self, d: &TextureDescription, mesh: &Mesh) -> Result<TextureMap> {
        let coords = tex_coords(d, mesh)?;
        let texture = match &d.source {
            TextureSource::Texture(t) => t.clone(),
            TextureSource::Image { path, color_space } => {
                self.image(path, *color_space).map_err(|e| {
                    d.source_location
                        .error(format!("cannot load the texture: {e}"))
                })?
            }
            TextureSource::Procedural {
                pattern,
                width,
                height,
            } => self.procedural(pattern, *width, *height).map_err(|e| {
                d.source_location
                    .error(format!("cannot make the texture: {e}"))
            })?,
        };
        Ok(TextureMap {
            texture,
            sampler: d.sampler,
            coords,
            scale: d.scale,
            offset: d.offset,
            rotation: 0.0,
        })
    }
}

/// The texture coordinates of a `texture` key on `mesh`: its uvs (which it
/// must have) or a two-part mapping, fitted where the key leaves it open.
pub(super) fn tex_coords(d: &TextureDescription, mesh: &Mesh) -> Result<TexCoords> {
    let at = &d.mapping_location;
    match d.mapping {
        MappingDescription::Uv => {
            if mesh.uvs.is_empty() {
                return Err(at.error(format!(
                    "mesh '{}' has no texture coordinates (uvs); give the texture a mapping, \
                     e.g. mapping = {{ surface = \"sphere\" }}",
                    mesh.name
                )));
            }
            Ok(TexCoords::Uv)
        }
        MappingDescription::TwoPart {
            surface,
            via,
            centre,
            axes,
            size,
            blend,
        } => {
            let fitted =
                TexCoords::fit(surface, via, mesh).map_err(|e| at.error(bare_message(e)))?;
            let TexCoords::TwoPart {
                mut mapping,
                centroid,
            } = fitted
            else {
                return Err(at.error("the fitted mapping is not a two-part mapping"));
            };
            let f = mapping.frame;
            let [x, y, z] = axes.unwrap_or(f.axes());
            let fs = f.size();
            let size = Vec3::new(
                size[0].unwrap_or(fs.x),
                size[1].unwrap_or(fs.y),
                size[2].unwrap_or(fs.z),
            );
            mapping.frame = Frame::new(centre.unwrap_or(f.centre()), x, y, z, size)
                .map_err(|e| at.error(bare_message(e)))?;
            mapping.box_blend = blend;
            Ok(TexCoords::TwoPart { mapping, centroid })
        }
    }
}

/// A library error's message without the "invalid …:" prefix.
pub(super) fn bare_message(e: Error) -> String {
    match e {
        Error::Invalid { message, .. } => message,
        other => other.to_string(),
    }
}
