//! `gloss info [SCENE]`: what a scene contains, as plain text on stdout —
//! render settings, camera, lights, each object (mesh source, vertices,
//! triangles, polygons, materials and their texture maps, shading, cull,
//! world-space bounds), totals.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use glam::{Mat4, Vec3};
use gloss::Environment;
use gloss::Result;
use gloss::{Encoding, EnvSource, Light, Projection, Reflection, Scene, TexCoords, TextureMap};

use gloss::scene_file::words::*;

use crate::args::{parse_size, Size};
use crate::scenes;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Scene file (TOML, or JSON by its .json extension), or a model alone (OBJ, glTF .gltf/.glb)
    /// framed by a default camera and lights; the built-in teapot scene when omitted.
    pub scene: Option<PathBuf>,
    /// Image size, overriding the scene (as `render --size`).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<Size>,
    /// Decode every image, as `render` does (without it, images are read only to their
    /// headers: the sizes and limits are the same, and the warnings that depend on texels,
    /// such as an ignored alpha channel, are not given).
    #[arg(long)]
    pub decode: bool,
    /// The memory budget of the scene's load, overriding its `[render] memory_limit` (as
    /// `render --memory-limit`) [default: 4 GiB].
    #[arg(long, value_name = "SIZE", value_parser = crate::args::parse_memory_limit)]
    pub memory_limit: Option<u64>,
    #[command(flatten)]
    pub untrusted: crate::scene_args::Untrusted,
}

pub fn run(a: InfoArgs) -> Result<()> {
    let options = scenes::LoadOptions {
        size: a.size,
        headers_only: !a.decode,
        memory_limit: a.memory_limit,
        ..Default::default()
    };
    let disk = gloss::resolve::Disk;
    let sandboxed;
    let files: &dyn gloss::resolve::Resolver = match &a.scene {
        Some(p) if a.untrusted.sandbox => {
            sandboxed = gloss::resolve::Sandbox::for_file(disk, p);
            &sandboxed
        }
        _ => &disk,
    };
    let loaded = scenes::load_with(a.scene.as_deref(), &options, files)?;
    scenes::print_warnings(&loaded.warnings);
    let title = match &loaded.path {
        Some(p) => p.display().to_string(),
        None => "built-in default scene".to_string(),
    };
    print!("{}", describe(&title, &loaded.scene, &loaded.mesh_sources));
    Ok(())
}

fn v3(v: Vec3) -> String {
    format!("({}, {}, {})", fmt_num(v.x), fmt_num(v.y), fmt_num(v.z))
}

/// Short numbers: up to 4 decimals, trailing zeros dropped.
fn fmt_num(x: f32) -> String {
    let s = format!("{x:.4}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// World-space bounds of `positions` under `m`, `None` when there is no finite point.
fn world_bounds(positions: &[Vec3], m: Mat4) -> Option<(Vec3, Vec3)> {
    let mut it = positions
        .iter()
        .map(|p| m.transform_point3(*p))
        .filter(|p| p.is_finite());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

/// The whole description as text.
pub fn describe(title: &str, scene: &Scene, mesh_sources: &[String]) -> String {
    let mut o = String::new();
    let s = &scene.settings;
    let _ = writeln!(o, "scene: {title}");
    let threads = if s.threads == 0 {
        "0 (one per core)".to_string()
    } else {
        s.threads.to_string()
    };
    let encoding = match s.encoding {
        Encoding::Srgb => "srgb",
        Encoding::Linear => "linear",
    };
    let bg = s.background;
    let _ = writeln!(
        o,
        "render: {}x{}, background ({}, {}, {}, {}), threads {threads}, encoding {encoding}",
        s.width,
        s.height,
        fmt_num(bg[0]),
        fmt_num(bg[1]),
        fmt_num(bg[2]),
        fmt_num(bg[3])
    );
    if let Some(env) = &s.environment {
        let _ = writeln!(o, "environment (background): {}", describe_env(env));
    }
    if s.bounces != 1 {
        let _ = writeln!(o, "bounces: {}", s.bounces);
    }
    let c = &scene.camera;
    let proj = match c.projection {
        Projection::Perspective { fov_y_deg } => {
            format!("perspective, fov {} deg", fmt_num(fov_y_deg))
        }
        Projection::Orthographic { height } => format!("orthographic, height {}", fmt_num(height)),
    };
    let _ = writeln!(
        o,
        "camera: eye {}, target {}, up {}, {proj}, near {}, far {}",
        v3(c.eye),
        v3(c.target),
        v3(c.up),
        fmt_num(c.near),
        fmt_num(c.far)
    );

    let _ = writeln!(o, "lights: {}", scene.lights.len());
    for (i, l) in scene.lights.iter().enumerate() {
        let line = match l {
            Light::Ambient { color } => format!("ambient, colour {}", v3(*color)),
            Light::Directional { direction, color, .. } => format!(
                "directional, direction {}, colour {}",
                v3(*direction),
                v3(*color)
            ),
            Light::Point {
                position,
                color,
                attenuation,
                ..
            } => format!(
                "point at {}, colour {}, attenuation 1/({} + {} d + {} d^2)",
                v3(*position),
                v3(*color),
                fmt_num(attenuation[0]),
                fmt_num(attenuation[1]),
                fmt_num(attenuation[2])
            ),
            Light::Spot {
                position,
                direction,
                color,
                attenuation,
                inner_deg,
                outer_deg,
                ..
            } => format!(
                "spot at {}, pointing {}, cone {}° to {}°, colour {}, attenuation 1/({} + {} d + {} d^2)",
                v3(*position),
                v3(*direction),
                fmt_num(*inner_deg),
                fmt_num(*outer_deg),
                v3(*color),
                fmt_num(attenuation[0]),
                fmt_num(attenuation[1]),
                fmt_num(attenuation[2])
            ),
        };
        let _ = writeln!(o, "  [{i}] {line}{}", shadow_text(l));
    }

    let _ = writeln!(o, "objects: {}", scene.objects.len());
    let (mut verts, mut tris, mut polys) = (0usize, 0usize, 0usize);
    let mut all: Option<(Vec3, Vec3)> = None;
    for (i, obj) in scene.objects.iter().enumerate() {
        let m = &obj.mesh;
        verts += m.positions.len();
        tris += m.triangles.len();
        polys += m.polygons.len();
        let _ = writeln!(o, "  [{i}] {}", obj.name);
        let source = mesh_sources
            .get(i)
            .map(String::as_str)
            .unwrap_or("(unknown)");
        let _ = writeln!(o, "      mesh: {} from {source}", m.name);
        let _ = writeln!(
            o,
            "      {} vertices, {} triangles, {} polygons; normals: {}, uvs: {}",
            m.positions.len(),
            m.triangles.len(),
            m.polygons.len(),
            if m.normals.is_empty() { "no" } else { "yes" },
            if m.uvs.is_empty() { "no" } else { "yes" }
        );
        let _ = writeln!(
            o,
            "      shading {}, cull {}, interpolation {}",
            word(SHADINGS, obj.shading),
            word(CULLS, obj.cull),
            word(INTERPOLATIONS, obj.interpolation)
        );
        match world_bounds(&m.positions, obj.world_from_object) {
            Some((lo, hi)) => {
                all = Some(match all {
                    Some((a, b)) => (a.min(lo), b.max(hi)),
                    None => (lo, hi),
                });
                let _ = writeln!(o, "      bounds (world): {} .. {}", v3(lo), v3(hi));
            }
            None => {
                let _ = writeln!(o, "      bounds (world): empty");
            }
        }
        let _ = writeln!(o, "      materials: {}", obj.materials.len());
        for (k, mat) in obj.materials.iter().enumerate() {
            let _ = writeln!(
                o,
                "        [{k}] {}: ka {}, kd {}, ks {}, shininess {}, emission {}, model {}{}",
                mat.name,
                v3(mat.ka),
                v3(mat.kd),
                v3(mat.ks),
                fmt_num(mat.shininess),
                v3(mat.emission),
                word(LIGHTING_MODELS, mat.model),
                alpha_text(mat)
            );
            let maps = [
                ("diffuse", mat.diffuse_map.as_ref()),
                ("specular", mat.specular_map.as_ref()),
                ("bump", mat.bump.as_ref().map(|b| &b.map)),
                ("normal", mat.normal_map.as_ref().map(|n| &n.map)),
            ];
            for (what, map) in maps {
                if let Some(map) = map {
                    let _ = writeln!(o, "            {what} map: {}", describe_map(map));
                }
            }
            if let Some(b) = &mat.bump {
                let _ = writeln!(
                    o,
                    "            bump strength {}, space {}",
                    fmt_num(b.strength),
                    word(BUMP_SPACES, b.space)
                );
            }
            if let Some(r) = &mat.reflection {
                let _ = writeln!(o, "            reflection: {}", describe_reflection(r));
            }
        }
    }
    let _ = writeln!(
        o,
        "total: {} object(s), {verts} vertices, {tris} triangles, {polys} polygons, {} light(s)",
        scene.objects.len(),
        scene.lights.len()
    );
    if let Some((lo, hi)) = all {
        let _ = writeln!(o, "scene bounds (world): {} .. {}", v3(lo), v3(hi));
    }
    o
}

/// An environment in words: its layout and size.
fn describe_env(env: &Environment) -> String {
    match env {
        Environment::Cube(c) => format!("cube map, faces {0}x{0}", c.face(0).image_size().0),
        Environment::Sphere(t) => format!("latitude-longitude {}", size(t)),
        Environment::Cylinder(t) => format!("cylinder {}", size(t)),
    }
}

/// A reflection in words: source, reflectivity, combine, filter.
fn describe_reflection(r: &Reflection) -> String {
    let source = match &r.source {
        EnvSource::Map(env) => describe_env(env),
        EnvSource::Scene { face_size } => {
            format!("cube map made from the scene, faces {face_size}x{face_size}")
        }
    };
    format!(
        "{source}, reflectivity {}, combine {}, filter {}",
        v3(r.reflectivity),
        word(COMBINES, r.combine),
        filter_word(r.sampler.min)
    )
}

/// An image's size, "WxH" (a stand-in's: the image it stands in for).
fn size(t: &gloss::Texture) -> String {
    let (w, h) = t.image_size();
    format!("{w}x{h}")
}

/// One texture map in words: size, levels, coordinates, sampler, transform.
fn describe_map(map: &TextureMap) -> String {
    let t = &map.texture;
    let coords = match &map.coords {
        TexCoords::Uv => "uv".to_string(),
        TexCoords::TwoPart { mapping, .. } => format!(
            "surface {} via {}, centre {}, size {}",
            word(SURFACES, mapping.surface),
            word(O_MAPPINGS, mapping.via),
            v3(mapping.frame.centre()),
            v3(mapping.frame.size())
        ),
    };
    let s = &map.sampler;
    format!(
        "{} ({} levels), {coords}, filter {}, mag_filter {}, wrap [{}, {}], scale ({}, {}), offset ({}, {})",
        size(t),
        t.image_levels(),
        filter_word(s.min),
        word(MAG_FILTERS, s.mag),
        word(WRAPS, s.wrap_u),
        word(WRAPS, s.wrap_v),
        fmt_num(map.scale.x),
        fmt_num(map.scale.y),
        fmt_num(map.offset.x),
        fmt_num(map.offset.y)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(fmt_num(1.0), "1");
        assert_eq!(fmt_num(0.12), "0.12");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(2.5e-7), "0");
    }

    #[test]
    fn describes_a_bench_scene() {
        let mesh = std::sync::Arc::new(gloss_llvmpipe::torus_mesh(4, 3).unwrap());
        let mut scene = Scene::default();
        scene.objects.push(gloss::Object {
            name: "t".into(),
            mesh,
            world_from_object: Mat4::from_translation(Vec3::X),
            materials: vec![Default::default()],
            shading: Default::default(),
            cull: Default::default(),
            interpolation: Default::default(),
        });
        let text = describe("x", &scene, &["code".into()]);
        assert!(
            text.contains("20 vertices, 24 triangles, 24 polygons"),
            "{text}"
        );
        assert!(
            text.contains("bounds (world): (-0.4, -1.4, -0.3464) .. (2.4, 1.4, 0.3464)"),
            "{text}"
        );
        assert!(text.contains("total: 1 object(s)"), "{text}");
    }
}

/// "; shadows: …" for a light that casts them, else "".
fn shadow_text(l: &Light) -> String {
    let (s, cube) = match *l {
        Light::Directional {
            shadow: Some(s), ..
        } => (s, false),
        Light::Point {
            shadow: Some(s), ..
        }
        | Light::Spot {
            shadow: Some(s), ..
        } => (s, true),
        _ => return String::new(),
    };
    let r = s.resolution_or_default(cube);
    let map = if cube {
        format!("cube map of 6 × {r}² texels")
    } else {
        format!("{r}² map")
    };
    let filter = match s.filter {
        gloss::ShadowFilter::Hard => "hard".to_string(),
        gloss::ShadowFilter::Pcf => format!("PCF {k}×{k}", k = s.kernel),
    };
    let fitted = match s.bounds {
        Some((lo, hi)) => format!(" over the box {} to {}", v3(lo), v3(hi)),
        None if cube => String::new(),
        None => " fitted to the scene".to_string(),
    };
    format!(
        "; shadows: {map}{fitted}, {filter}, bias {} + {}·tan θ texels",
        fmt_num(s.bias),
        fmt_num(s.slope_bias)
    )
}

/// ", alpha …" for a material whose alpha matters or is not 1, else "".
fn alpha_text(m: &gloss::Material) -> String {
    match m.alpha_mode {
        gloss::AlphaMode::Opaque if m.alpha == 1.0 => String::new(),
        gloss::AlphaMode::Opaque => format!(", alpha {} (drawn opaque)", fmt_num(m.alpha)),
        gloss::AlphaMode::Mask { cutoff } => {
            format!(
                ", alpha {}, masked at {}",
                fmt_num(m.alpha),
                fmt_num(cutoff)
            )
        }
        gloss::AlphaMode::Blend => format!(", alpha {}, blended", fmt_num(m.alpha)),
    }
}
