//! `gloss render [SCENE] -o OUT`: load (or build the default scene), apply the
//! command-line overrides, render, write the file by its extension — each
//! slow step on a worker thread while the main thread shows its progress
//! (`progress.rs`: only on a terminal, only after a second).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use gloss::output::{self, Format};
use gloss::{Error, Progress, Renderer, Result, Scene};

use crate::args::{
    parse_anisotropy, parse_background, parse_crease, parse_exposure, parse_filter, parse_fit,
    parse_fov, parse_on_off, parse_orbit, parse_pass, parse_point, parse_samples, parse_size,
    parse_texture_side, parse_view, CullArg, EncodingArg, FilterArg, ShadingArg, Size, ToneMapArg,
};
use crate::progress::{self, Status, Watched};
use crate::scenes;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// Output image; the format follows the extension: .png (8-bit), .exr (linear float), .hdr.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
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
    /// Also write a diagnostic pass beside the picture, as OUTPUT's name with `.NAME` before the
    /// extension (a PNG made viewable, or HDR values; with an EXR output all passes go into
    /// OUTPUT's name with `.passes.exr`, a layer each): depth, normal, geometric_normal, uv,
    /// barycentric, triangle_id, facing, mip_level, texel_density, anisotropy, wireframe,
    /// triangle_wireframe, gouraud_vs_phong (docs/passes.md). May be given several times.
    #[arg(long = "pass", value_name = "NAME", value_parser = parse_pass)]
    pub passes: Vec<gloss::PassKind>,
    /// Treat every warning as an error: exit non-zero (before rendering for the scene's
    /// warnings, without writing the picture for a frame in which nothing was drawn).
    #[arg(long)]
    pub strict: bool,
}

/// The warnings of one command: printed as they come, counted for `--strict`.
struct Warnings {
    strict: bool,
    count: usize,
}

impl Warnings {
    fn add(&mut self, w: String) {
        scenes::print_warnings(std::slice::from_ref(&w));
        self.count += 1;
    }

    /// With `--strict`, an error once any warning was given.
    fn check(&self, when: &str) -> Result<()> {
        match self.strict && self.count > 0 {
            true => Err(Error::Invalid {
                what: "input (--strict)",
                message: format!(
                    "{} warning(s) {when}; without --strict they would not stop the render",
                    self.count
                ),
            }),
            false => Ok(()),
        }
    }
}

pub fn run(a: RenderArgs) -> Result<()> {
    // Fail before rendering on what would fail after it.
    Format::from_path(&a.output)?;
    check_parent_dir(&a.output)?;

    let show = std::io::stderr().is_terminal();
    let files = Watched::new(gloss::resolve::Disk);
    let first = a
        .scene
        .clone()
        .unwrap_or_else(|| "the default scene".into());
    let loaded = progress::run(
        show,
        || files.status(&first),
        || {
            let options = scenes::LoadOptions {
                size: a.size,
                max_texture_side: a.max_texture_side,
                crease_deg: a.crease_angle,
                headers_only: false,
            };
            scenes::load_with(a.scene.as_deref(), &options, &files)
        },
    )?;
    let mut warn = Warnings {
        strict: a.strict,
        count: 0,
    };
    for w in loaded
        .warnings
        .into_iter()
        .chain(loaded.scene.empty_mesh_warnings())
    {
        warn.add(w);
    }
    let model_alone = a
        .scene
        .as_deref()
        .is_some_and(gloss::scene_file::is_model_file);
    let mut scene = loaded.scene;
    set_camera(&mut scene, &a, model_alone);
    if let Some(b) = a.background {
        scene.settings.background = b;
    }
    if let Some(c) = a.cull {
        for o in &mut scene.objects {
            o.cull = c.into();
        }
    }
    if a.filter.is_some() || a.max_anisotropy.is_some() {
        let maps = override_samplers(&mut scene, a.filter, a.max_anisotropy);
        if maps == 0 {
            warn.add("--filter / --max-anisotropy: the scene has no textures".to_string());
        }
    }
    if let Some(s) = a.shading {
        let unused = scene.set_shading(s.into());
        if unused > 0 {
            warn.add(format!(
                "--shading: {unused} object(s) have bump or normal maps, which act in Phong \
                 shading only: they have no effect in this mode"
            ));
        }
    }
    if let Some(t) = a.threads {
        scene.settings.threads = t as usize;
    }
    if let Some(e) = a.encoding {
        scene.settings.encoding = e.into();
    }
    if let Some(n) = a.samples {
        scene.settings.samples = n;
    }
    if scene.settings.samples == 0 {
        // Neither the scene nor the command chose: anti-aliased.
        scene.settings.samples = gloss::RenderSettings::DEFAULT_PICTURE_SAMPLES;
    }
    if let Some(k) = a.supersample {
        scene.settings.supersample = k;
    }
    if let Some(e) = a.exposure {
        scene.settings.exposure = e;
    }
    if let Some(t) = a.tone_map {
        scene.settings.tone_map = t.into();
    }
    if let Some(on) = a.shadows {
        if scene.set_shadows(on) == 0 {
            warn.add("--shadows: the scene has no directional, point or spot light".to_string());
        }
    }

    // After the camera and cull flags: what this camera will not show.
    for w in scene.culled_object_warnings() {
        warn.add(w);
    }
    warn.check("before rendering")?;

    let renderer = Renderer::new(scene.settings.threads)?;
    let start = Instant::now();
    let watch = Progress::default();
    let frame = progress::run(
        show,
        || progress::render_status(&watch),
        || renderer.render_with_progress(&scene, &watch),
    )?;
    let elapsed = start.elapsed();
    if let Some(w) = scene.blank_frame_warning(&frame) {
        warn.add(w);
        warn.check("after rendering: the picture was not written")?;
    }
    let writing = Status {
        what: format!("writing {}", a.output.display()),
        counts: None,
    };
    progress::run(
        show,
        || writing.clone(),
        || output::save(&frame, &a.output, scene.settings.display()),
    )?;
    println!(
        "{}: {}x{}, {} object(s), rendered in {:.1} ms",
        a.output.display(),
        frame.width(),
        frame.height(),
        scene.objects.len(),
        elapsed.as_secs_f64() * 1e3
    );
    write_passes(&renderer, &scene, &a.output, &a.passes)
}

/// The `--pass` images beside `output`: for a PNG each its own viewable
/// picture with linear 8-bit values (`out.png` → `out.depth.png`), for an
/// HDR each its values (`out.depth.hdr`), for an EXR all their values in
/// one file, a layer per pass (`out.exr` → `out.passes.exr`).
fn write_passes(
    renderer: &Renderer,
    scene: &Scene,
    output: &Path,
    kinds: &[gloss::PassKind],
) -> Result<()> {
    if kinds.is_empty() {
        return Ok(());
    }
    let format = Format::from_path(output)?;
    let images = renderer.passes(scene, kinds)?;
    if format == Format::Exr {
        let path = pass_path(output, "passes");
        let layers: Vec<(&str, &gloss::Framebuffer)> =
            images.iter().map(|i| (i.kind.name(), &i.values)).collect();
        output::save_exr_layers(&path, &layers)?;
        let names: Vec<&str> = layers.iter().map(|l| l.0).collect();
        println!(
            "{}: the passes {}, a layer each",
            path.display(),
            names.join(", ")
        );
        return Ok(());
    }
    for image in images {
        let path = pass_path(output, image.kind.name());
        match format {
            Format::Png => output::save(&image.display(), &path, gloss::Encoding::Linear)?,
            _ => output::save(&image.values, &path, gloss::Encoding::Linear)?,
        }
        println!("{}: the {} pass", path.display(), image.kind.name());
    }
    Ok(())
}

/// `dir/out.png` with pass `depth` → `dir/out.depth.png`.
fn pass_path(output: &Path, pass: &str) -> PathBuf {
    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    let name = match output.extension() {
        Some(ext) => format!("{stem}.{pass}.{}", ext.to_string_lossy()),
        None => format!("{stem}.{pass}"),
    };
    output.with_file_name(name)
}

/// The camera flags: `--view`, `--orbit`, `--fit` (and for a model alone
/// `--fov`) frame the objects anew (`Scene::frame`); then `--eye`,
/// `--target`, `--up` and `--fov` set the camera's own fields, and when
/// any of them was given its near and far planes are fitted to the
/// objects' bounds as seen from the new eye.
fn set_camera(scene: &mut Scene, a: &RenderArgs, model_alone: bool) {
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
fn check_parent_dir(path: &Path) -> Result<()> {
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
