//! What every command that renders shares: the scene argument's overrides
//! (`--shading`, `--size`, `--samples`, `--filter`, the camera, …) as one
//! clap struct, the scene they make (loaded, then overridden in one fixed
//! order), the warnings counted for `--strict`, and the render itself with
//! its progress display. `gloss render`, `gloss compare` and `gloss
//! profile` go through these, so an option means the same in each.

use std::path::Path;

use clap::Args;
use gloss::{Error, Framebuffer, Progress, Renderer, Result, Scene};

use crate::args::{
    parse_anisotropy, parse_background, parse_crease, parse_exposure, parse_filter, parse_fit,
    parse_fov, parse_memory_limit, parse_on_off, parse_orbit, parse_point, parse_samples,
    parse_size, parse_texture_side, parse_view, CullArg, EncodingArg, FilterArg, ShadingArg, Size,
    ToneMapArg,
};
use crate::progress::{self, Watched};
use crate::scenes;
use gloss::scene_file::edit::Edit;

/// The overrides of a scene. Every field is an `Option` without a default,
/// so that a parse of one option alone (`--vary shading=phong`, vary.rs)
/// sets that field only.
#[derive(Args, Clone, Debug, Default)]
pub struct Overrides {
    /// Shading of every object, overriding the scene.
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Image size, overriding the scene [default scene: 800x600].
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<Size>,
    /// Worker threads, overriding the scene (0 = one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(0..=gloss::limit::MAX_THREADS as i64))]
    pub threads: Option<u16>,
    /// How linear colour becomes 8-bit PNG values, overriding the scene.
    #[arg(long, value_enum)]
    pub encoding: Option<EncodingArg>,
    /// Multisample anti-aliasing: samples per pixel (1, 2, 4, 8 or 16), overriding the scene
    /// [default: the scene's `samples`, else 4].
    #[arg(long, value_name = "N", value_parser = parse_samples)]
    pub samples: Option<u32>,
    /// Supersampling: render K×K times larger and average each K×K block in linear light
    /// (1-8), overriding the scene [default: 1].
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=8))]
    pub supersample: Option<u32>,
    /// Exposure in stops before the tone curve (8-bit output), overriding the scene [default: 0].
    #[arg(long, value_name = "STOPS", value_parser = parse_exposure, allow_hyphen_values = true)]
    pub exposure: Option<f32>,
    /// Tone curve of 8-bit output, overriding the scene [default: none].
    #[arg(long, value_enum)]
    pub tone_map: Option<ToneMapArg>,
    /// Shadows of every directional, point and spot light, overriding the scene: `on` gives
    /// the lights without shadow settings the defaults, `off` turns every shadow off.
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    pub shadows: Option<bool>,
    /// Minification filter of every texture, overriding the scene: nearest, linear, bilinear,
    /// nearest_mipmap_nearest, linear_mipmap_nearest, nearest_mipmap_linear,
    /// linear_mipmap_linear, trilinear, anisotropic, ewa (nearest also magnifies nearest).
    #[arg(long, value_name = "MODE", value_parser = parse_filter)]
    pub filter: Option<FilterArg>,
    /// Largest footprint elongation anisotropic and EWA filtering follow (1-64), for every texture.
    #[arg(long, value_name = "N", value_parser = parse_anisotropy)]
    pub max_anisotropy: Option<f32>,
    /// Largest width and height of every texture the scene loads or makes: images, MTL maps,
    /// environments and procedural patterns (the scene's `texture_limits` sides).
    #[arg(long, value_name = "N", value_parser = parse_texture_side)]
    pub max_texture_side: Option<u32>,
    /// The camera's direction for framing the model (or re-framing a scene): front, back,
    /// left, right, top, bottom or iso [default for a model alone: a three-quarter view,
    /// 35 degrees around and 25 up].
    #[arg(long, value_name = "NAME", value_parser = parse_view, help_heading = "Camera")]
    pub view: Option<gloss::Framing>,
    /// The framing direction in degrees: around from the front (+z, towards +x) and above
    /// the horizontal.
    #[arg(long, value_name = "AZIMUTH,ELEVATION", value_parser = parse_orbit, allow_hyphen_values = true, help_heading = "Camera")]
    pub orbit: Option<(f32, f32)>,
    /// How far out the framed model reaches: its farthest vertex at this share of the way
    /// from the frame's centre to its edge (0-1) [default: 0.8].
    #[arg(long, value_name = "F", value_parser = parse_fit, help_heading = "Camera")]
    pub fit: Option<f32>,
    /// The camera's position, overriding the scene's or the framing's.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, help_heading = "Camera")]
    pub eye: Option<glam::Vec3>,
    /// The point the camera looks at.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, help_heading = "Camera")]
    pub target: Option<glam::Vec3>,
    /// The camera's up direction.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, help_heading = "Camera")]
    pub up: Option<glam::Vec3>,
    /// The vertical field of view in degrees (1-170) [default for a model alone: 40].
    #[arg(long, value_name = "DEG", value_parser = parse_fov, help_heading = "Camera")]
    pub fov: Option<f32>,
    /// The background colour, linear R,G,B or R,G,B,A, overriding the scene.
    #[arg(long, value_name = "R,G,B", value_parser = parse_background)]
    pub background: Option<[f32; 4]>,
    /// Which faces every object drops, overriding the scene and the model's own.
    #[arg(long, value_enum)]
    pub cull: Option<CullArg>,
    /// Crease angle of every object's vertex normals in degrees (0-180), as the scene file's
    /// `crease_angle`: it shapes the normals Gloss makes for meshes whose file has none (normals
    /// given in the file are kept) [default for meshes without normals: 60].
    #[arg(long, value_name = "DEG", value_parser = parse_crease)]
    pub crease_angle: Option<f32>,
    /// The memory budget of the scene's load, overriding its `[render] memory_limit`:
    /// bytes, or a size such as 512MiB, "4 GiB", 2GB (docs/robustness.md, "Budgets")
    /// [default: 4 GiB].
    #[arg(long, value_name = "SIZE", value_parser = parse_memory_limit)]
    pub memory_limit: Option<u64>,
}

/// `--sandbox`, shared by every command that loads a scene.
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct Untrusted {
    /// Read only files inside the scene file's folder, for a scene (or model) from someone
    /// else: a mesh, MTL, texture, environment or glTF buffer path that is absolute, climbs
    /// out with `..` or follows a symbolic link out of the folder is an error naming its key
    /// (docs/robustness.md, "Paths and sandbox").
    #[arg(long)]
    pub sandbox: bool,
}

/// The warnings of one command: printed as they come (each text once,
/// however many renders meet it), counted for `--strict`.
pub struct Warnings {
    strict: bool,
    seen: Vec<String>,
}

impl Warnings {
    pub fn new(strict: bool) -> Warnings {
        Warnings {
            strict,
            seen: Vec::new(),
        }
    }

    pub fn add(&mut self, w: String) {
        if !self.seen.contains(&w) {
            scenes::print_warnings(std::slice::from_ref(&w));
            self.seen.push(w);
        }
    }

    /// With `--strict`, an error once any warning was given.
    pub fn check(&self, when: &str) -> Result<()> {
        match self.strict && !self.seen.is_empty() {
            true => Err(Error::Invalid {
                what: "input (--strict)",
                message: format!(
                    "{} warning(s) {when}; without --strict they would not stop the render",
                    self.seen.len()
                ),
            }),
            false => Ok(()),
        }
    }
}

/// The scene `path` names (the built-in scene for `None`), its keys set by
/// `edits` (`gloss::scene_file::edit`), loaded with the overrides that act on loading
/// (`--size`, `--max-texture-side`, `--crease-angle`), then overridden by
/// the others. Warnings go to `warn`; the loading shows its progress when
/// `show`. With `sandbox`, every file the scene names must lie inside the
/// scene file's folder (`gloss::resolve::Sandbox`, docs/robustness.md).
pub fn prepare(
    path: Option<&Path>,
    o: &Overrides,
    edits: &[Edit],
    warn: &mut Warnings,
    show: bool,
    sandbox: bool,
) -> Result<Scene> {
    let disk = gloss::resolve::Disk;
    let sandboxed;
    let inner: &dyn gloss::resolve::Resolver = match path {
        Some(p) if sandbox => {
            sandboxed = gloss::resolve::Sandbox::for_file(disk, p);
            &sandboxed
        }
        _ => &disk,
    };
    let files = Watched::new(inner);
    let first = path.map_or_else(|| "the default scene".into(), Path::to_path_buf);
    let loaded = progress::run(
        show,
        || files.status(&first),
        || {
            let options = scenes::LoadOptions {
                size: o.size,
                max_texture_side: o.max_texture_side,
                crease_deg: o.crease_angle,
                memory_limit: o.memory_limit,
                headers_only: false,
                edits,
            };
            scenes::load_with(path, &options, &files)
        },
    )?;
    for w in loaded
        .warnings
        .into_iter()
        .chain(loaded.scene.empty_mesh_warnings())
    {
        warn.add(w);
    }
    let model_alone = path.is_some_and(gloss::scene_file::is_model_file);
    let mut scene = loaded.scene;
    set_camera(&mut scene, o, model_alone);
    apply(&mut scene, o, warn);
    // After the camera and cull flags: what this camera will not show.
    for w in scene.culled_object_warnings() {
        warn.add(w);
    }
    Ok(scene)
}

/// The overrides that act on a loaded scene, other than the camera's.
fn apply(scene: &mut Scene, o: &Overrides, warn: &mut Warnings) {
    if let Some(b) = o.background {
        scene.settings.background = b;
    }
    if let Some(c) = o.cull {
        for obj in &mut scene.objects {
            obj.cull = c.into();
        }
    }
    if o.filter.is_some() || o.max_anisotropy.is_some() {
        let maps = override_samplers(scene, o.filter, o.max_anisotropy);
        if maps == 0 {
            warn.add("--filter / --max-anisotropy: the scene has no textures".to_string());
        }
    }
    if let Some(s) = o.shading {
        let unused = scene.set_shading(s.into());
        if unused > 0 {
            warn.add(format!(
                "--shading: {unused} object(s) have bump or normal maps, which act in Phong \
                 shading only: they have no effect in this mode"
            ));
        }
    }
    let settings = &mut scene.settings;
    if let Some(t) = o.threads {
        settings.threads = t as usize;
    }
    if let Some(e) = o.encoding {
        settings.encoding = e.into();
    }
    if let Some(n) = o.samples {
        settings.samples = n;
    }
    if settings.samples == 0 {
        // Neither the scene nor the command chose: anti-aliased.
        settings.samples = gloss::RenderSettings::DEFAULT_PICTURE_SAMPLES;
    }
    if let Some(k) = o.supersample {
        settings.supersample = k;
    }
    if let Some(e) = o.exposure {
        settings.exposure = e;
    }
    if let Some(t) = o.tone_map {
        settings.tone_map = t.into();
    }
    if let Some(on) = o.shadows {
        if scene.set_shadows(on) == 0 {
            warn.add("--shadows: the scene has no directional, point or spot light".to_string());
        }
    }
}

/// Renders `scene` with `renderer`, showing the stages when `show`; a
/// frame in which nothing was drawn is a warning (an error with `--strict`).
pub fn render(
    renderer: &Renderer,
    scene: &Scene,
    warn: &mut Warnings,
    show: bool,
) -> Result<Framebuffer> {
    let watch = Progress::default();
    let frame = progress::run_stoppable(
        show,
        || progress::render_status(&watch),
        &|| watch.cancel(),
        || renderer.render_with_progress(scene, &watch),
    )?;
    if let Some(w) = scene.blank_frame_warning(&frame) {
        warn.add(w);
        warn.check("after rendering: the picture was not written")?;
    }
    Ok(frame)
}

/// [`render`] for 8-bit output alone: the picture encoded by the scene's
/// display transform in the tile pass (`Renderer::render_rgba8`, the bytes
/// of `render` + `to_rgba8`), with the same warning for a blank frame.
pub fn render_rgba8(
    renderer: &Renderer,
    scene: &Scene,
    warn: &mut Warnings,
    show: bool,
) -> Result<gloss::Rgba8Image> {
    let watch = Progress::default();
    let mut picture = gloss::Rgba8Image::default();
    progress::run_stoppable(
        show,
        || progress::render_status(&watch),
        &|| watch.cancel(),
        || renderer.render_rgba8_into(scene, scene.settings.display(), &mut picture, &watch),
    )?;
    if let Some(w) = scene.blank_picture_warning(&picture) {
        warn.add(w);
        warn.check("after rendering: the picture was not written")?;
    }
    Ok(picture)
}

/// The camera flags: `--view`, `--orbit`, `--fit` (and for a model alone
/// `--fov`) frame the objects anew (`Scene::frame`); then `--eye`,
/// `--target`, `--up` and `--fov` set the camera's own fields, and when
/// any of them was given its near and far planes are fitted to the
/// objects' bounds as seen from the new eye.
fn set_camera(scene: &mut Scene, a: &Overrides, model_alone: bool) {
    let reframe = a.view.is_some() || a.orbit.is_some() || a.fit.is_some();
    if reframe || (model_alone && a.fov.is_some()) {
        let mut framing = a.view.unwrap_or_default();
        if let Some((az, el)) = a.orbit {
            (framing.azimuth_deg, framing.elevation_deg) = (az, el);
        }
        framing.fill = a.fit.unwrap_or(framing.fill);
        framing.fov_y_deg = a.fov.unwrap_or(framing.fov_y_deg);
        let aspect = scene.settings.width as f32 / scene.settings.height.max(1) as f32;
        scene.camera = scene.frame(aspect, &framing);
    }
    let c = &mut scene.camera;
    c.eye = a.eye.unwrap_or(c.eye);
    c.target = a.target.unwrap_or(c.target);
    c.up = a.up.unwrap_or(c.up);
    if let (Some(f), gloss::Projection::Perspective { fov_y_deg }) = (a.fov, &mut c.projection) {
        *fov_y_deg = f;
    }
    if a.eye.is_some() || a.target.is_some() {
        let mut camera = scene.camera;
        scene.fit_depth(&mut camera);
        scene.camera = camera;
    }
}

/// Sets the filter (and, for `nearest`, the magnification filter) and the
/// maximum anisotropy of every texture lookup (`Scene::set_texture_filter`).
/// Returns how many there were.
pub fn override_samplers(
    scene: &mut Scene,
    filter: Option<FilterArg>,
    max_anisotropy: Option<f32>,
) -> usize {
    scene.set_texture_filter(
        filter.map(|f| f.min),
        filter.and_then(|f| f.mag),
        max_anisotropy,
    )
}

/// An output file's folder must exist (the current folder for a bare name)
/// and take a new file: checked with a probe file made and removed there,
/// so that a read-only folder fails before the render, not after it.
pub fn check_parent_dir(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("the folder {} does not exist", dir.display()),
            ),
        });
    }
    let probe = dir.join(format!(".gloss-write-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                e.kind(),
                format!("cannot write in the folder {}: {e}", dir.display()),
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::parse_filter;
    use gloss::{MagFilter, MinFilter, Sampler};

    #[test]
    fn filter_override_reaches_every_map() {
        let text = "[[objects]]\nmesh = { shape = \"cube\" }\n\
                    texture = { procedural = \"checker\", size = 8, filter = \"ewa\", mag_filter = \"linear\" }\n\
                    specular_texture = { procedural = \"wood\", size = 8 }\n\
                    [[objects]]\nmesh = { shape = \"plane\" }\n";
        let mut scene =
            gloss::scene_file::from_str(text, gloss::scene_file::Format::Toml, Path::new("t.toml"))
                .unwrap()
                .scene;
        // A bump map and a reflection on the plane: their lookups too.
        let tex = scene.objects[0].materials[0]
            .diffuse_map
            .as_ref()
            .unwrap()
            .texture
            .clone();
        let plane = &mut scene.objects[1].materials[0];
        plane.bump = Some(gloss::BumpMap {
            map: gloss::TextureMap::uv(tex, Sampler::default()),
            strength: 1.0,
            space: Default::default(),
        });
        plane.reflection = Some(gloss::Reflection {
            source: gloss::EnvSource::Scene { face_size: 8 },
            sampler: Sampler::default(),
            reflectivity: glam::Vec3::splat(0.5),
            combine: Default::default(),
        });
        let nearest = parse_filter("nearest").unwrap();
        let n = override_samplers(&mut scene, Some(nearest), Some(4.0));
        let slots = scene.objects[0].materials.len();
        assert_eq!(n, 2 * slots + 2);
        let plane = &scene.objects[1].materials[0];
        for s in [
            plane.bump.as_ref().unwrap().map.sampler,
            plane.reflection.as_ref().unwrap().sampler,
        ] {
            assert_eq!(
                (s.min, s.mag, s.max_anisotropy),
                (MinFilter::Nearest, MagFilter::Nearest, 4.0)
            );
        }
        for m in &scene.objects[0].materials {
            for map in [&m.diffuse_map, &m.specular_map] {
                let s = map.as_ref().unwrap().sampler;
                assert_eq!((s.min, s.mag), (MinFilter::Nearest, MagFilter::Nearest));
                assert_eq!(s.max_anisotropy, 4.0);
            }
        }
        // A filter without a magnification part leaves magnification alone.
        let tri = parse_filter("trilinear").unwrap();
        override_samplers(&mut scene, Some(tri), None);
        let s = scene.objects[0].materials[0]
            .diffuse_map
            .as_ref()
            .unwrap()
            .sampler;
        assert_eq!(
            (s.min, s.mag, s.max_anisotropy),
            (MinFilter::LinearMipmapLinear, MagFilter::Nearest, 4.0)
        );
        assert!(scene.objects[1].materials[0].diffuse_map.is_none());
        assert_ne!(s, Sampler::default());
    }
}
