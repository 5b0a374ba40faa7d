//! An object's materials from its mesh's MTL materials: one per slot, the
//! MTL's maps loaded with their options, every problem a warning (the
//! module contract in `mod.rs`, "Materials").

use super::textures::*;
use super::*;

/// Most material slots a mesh may use.
pub(super) const MAX_MATERIAL_SLOTS: usize = 1 << 16;

/// Which MTL maps the object's own keys replace (and so are not loaded).
#[derive(Clone, Copy)]
pub(super) struct MapOverrides {
    pub(super) diffuse: bool,
    pub(super) specular: bool,
    pub(super) bump: bool,
    pub(super) normal: bool,
}

/// One material per slot of `mesh` (see the module doc).
pub(super) fn materials_for(
    mesh: &Mesh,
    given: Option<&Material>,
    at: &Location,
    warnings: &mut Vec<String>,
    textures: &mut TextureCache,
    overrides: MapOverrides,
) -> Result<Vec<Material>> {
    let used = mesh
        .triangle_material
        .iter()
        .max()
        .map_or(0, |m| *m as usize + 1);
    let slots = used.max(mesh.materials.len()).max(1);
    if slots > MAX_MATERIAL_SLOTS {
        return Err(at.error(format!(
            "the mesh uses {slots} material slots; at most {MAX_MATERIAL_SLOTS} are supported"
        )));
    }
    Ok(match given {
        Some(m) => vec![m.clone(); slots],
        None => (0..slots)
            .map(|i| match mesh.materials.get(i) {
                Some(mtl) => {
                    let mut m = from_mtl(mtl, at, warnings);
                    let has_uvs = !mesh.uvs.is_empty();
                    let mut map = |statement: &str,
                                   path: Option<&str>,
                                   options: &str,
                                   space: ColorSpace,
                                   warnings: &mut Vec<String>| {
                        mtl_map(
                            mtl, statement, path, options, space, has_uvs, at, warnings, textures,
                        )
                    };
                    if !overrides.diffuse {
                        m.diffuse_map = map(
                            "map_Kd",
                            mtl.map_kd.as_deref(),
                            &mtl.map_kd_options,
                            ColorSpace::Srgb,
                            warnings,
                        )
                        .map(|(t, _)| t);
                    }
                    if !overrides.specular {
                        m.specular_map = map(
                            "map_Ks",
                            mtl.map_ks.as_deref(),
                            &mtl.map_ks_options,
                            ColorSpace::Srgb,
                            warnings,
                        )
                        .map(|(t, _)| t);
                    }
                    if !overrides.bump {
                        m.bump = map(
                            "bump",
                            mtl.map_bump.as_deref(),
                            &mtl.map_bump_options,
                            ColorSpace::Linear,
                            warnings,
                        )
                        .map(|(map, bm)| BumpMap {
                            map,
                            strength: bm.unwrap_or(1.0),
                            space: BumpSpace::Surface,
                        });
                    }
                    if !overrides.normal {
                        m.normal_map = map(
                            "norm",
                            mtl.map_norm.as_deref(),
                            &mtl.map_norm_options,
                            ColorSpace::Linear,
                            warnings,
                        )
                        .map(|(map, _)| NormalMap { map, scale: 1.0 });
                    }
                    m
                }
                None => Material::default(),
            })
            .collect(),
    })
}

/// An MTL map (`map_Kd`, `map_Ks`: sRGB colour; `bump`, `norm`: linear
/// data) as a [`TextureMap`] through the mesh's uvs, its path relative to
/// the MTL's folder and its options applied ([`mtl_options`]), with the
/// `-bm` value of a `bump` statement. Every failure is a warning and `None`.
#[allow(clippy::too_many_arguments)]
pub(super) fn mtl_map(
    mtl: &MtlMaterial,
    statement: &str,
    path: Option<&str>,
    options: &str,
    space: ColorSpace,
    has_uvs: bool,
    at: &Location,
    warnings: &mut Vec<String>,
    textures: &mut TextureCache,
) -> Option<(TextureMap, Option<f32>)> {
    let path = path?;
    let full = mtl.dir.join(path);
    let prefix = format!(
        "{}: material \"{}\": {statement} '{path}'",
        at.key, mtl.name
    );
    if !has_uvs {
        warnings.push(format!(
            "{prefix}: the mesh has no texture coordinates (vt); the map is not used"
        ));
        return None;
    }
    if !textures.files.is_file(&full) {
        // The OBJ loader has already said that the file is missing.
        let said = warnings
            .iter()
            .any(|w| w.contains(&format!("'{path}' not found")));
        if !said {
            warnings.push(format!(
                "{prefix} not found ({}); the map is not used",
                full.display()
            ));
        }
        return None;
    }
    let (sampler, scale, offset, bm) = mtl_options(options, statement == "bump", &mut |w| {
        warnings.push(format!("{prefix}: {w}"))
    });
    match textures.image(&full, space) {
        Ok(texture) => Some((
            TextureMap {
                texture,
                sampler,
                coords: TexCoords::Uv,
                scale,
                offset,
                rotation: 0.0,
            },
            bm,
        )),
        Err(e) => {
            warnings.push(format!(
                "{prefix}: cannot load the texture ({e}); the map is not used"
            ));
            None
        }
    }
}

/// The MTL texture options Gloss honours: `-s u [v [w]]` (scale, v and w
/// default 1), `-o u [v [w]]` (offset, default 0), `-clamp on|off` (wrap
/// clamp on both axes) and, with `bump` (a bump statement), `-bm k` (the
/// bump multiplier, returned). Any other option, and a malformed one, is
/// reported through `warn` and ignored. (`w` is for 3D textures and is
/// ignored.)
pub(super) fn mtl_options(
    options: &str,
    bump: bool,
    warn: &mut dyn FnMut(String),
) -> (Sampler, Vec2, Vec2, Option<f32>) {
    let mut sampler = Sampler::default();
    let mut scale = Vec2::ONE;
    let mut offset = Vec2::ZERO;
    let mut bm = None;
    let toks: Vec<&str> = options.split_whitespace().collect();
    let mut i = 0;
    while i < toks.len() {
        let name = toks[i];
        i += 1;
        let start = i;
        // An option's arguments run to the next option name ("-0.5" is a number).
        while i < toks.len() && !(toks[i].starts_with('-') && toks[i].parse::<f32>().is_err()) {
            i += 1;
        }
        let args = &toks[start..i];
        let numbers: Option<Vec<f32>> = args
            .iter()
            .map(|a| a.parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect();
        match (name, numbers) {
            ("-s" | "-o", Some(v)) if (1..=3).contains(&v.len()) => {
                let d = if name == "-s" { 1.0 } else { 0.0 };
                let uv = Vec2::new(v[0], v.get(1).copied().unwrap_or(d));
                if name == "-s" {
                    scale = uv;
                } else {
                    offset = uv;
                }
            }
            ("-clamp", _) if args == ["on"] => {
                sampler.wrap_u = Wrap::Clamp;
                sampler.wrap_v = Wrap::Clamp;
            }
            ("-clamp", _) if args == ["off"] => {
                sampler.wrap_u = Wrap::Repeat;
                sampler.wrap_v = Wrap::Repeat;
            }
            ("-bm", Some(v)) if bump && v.len() == 1 => bm = Some(v[0]),
            ("-bm", _) if bump => warn(format!(
                "option -bm {} is malformed (one number); ignored",
                args.join(" ")
            )),
            ("-s" | "-o" | "-clamp", _) => warn(format!(
                "option {name} {} is malformed; ignored",
                args.join(" ")
            )),
            _ => warn(format!("option {name} is not supported; ignored")),
        }
    }
    (sampler, scale, offset, bm)
}

/// An MTL material as a Phong [`Material`]; unusable values (negative or not
/// finite) fall back to the default with a warning.
pub(super) fn from_mtl(mtl: &MtlMaterial, at: &Location, warnings: &mut Vec<String>) -> Material {
    let d = Material::default();
    let mut warn = |what: &str| {
        warnings.push(format!(
            "{}: material \"{}\": {what} is negative or not finite; using the default",
            at.key, mtl.name
        ))
    };
    let mut color = |v: Option<Vec3>, default: Vec3, what: &str| match v {
        Some(c) if c.is_finite() && c.min_element() >= 0.0 => c,
        Some(_) => {
            warn(what);
            default
        }
        None => default,
    };
    let ka = color(mtl.ka, d.ka, "Ka");
    let kd = color(mtl.kd, d.kd, "Kd");
    let ks = color(mtl.ks, d.ks, "Ks");
    let emission = color(mtl.ke, d.emission, "Ke");
    let shininess = match mtl.ns {
        Some(n) if n.is_finite() && n >= 0.0 => n,
        Some(_) => {
            warnings.push(format!(
                "{}: material \"{}\": Ns is negative or not finite; using the default",
                at.key, mtl.name
            ));
            d.shininess
        }
        None => d.shininess,
    };
    // Opacity: `d`, else 1 − `Tr` (d wins where both are given, as obj2gltf reads them).
    let alpha = match mtl.d.or(mtl.tr.map(|t| 1.0 - t)) {
        Some(a) if (0.0..=1.0).contains(&a) => a,
        Some(_) => {
            warnings.push(format!(
                "{}: material \"{}\": d (or 1 − Tr) is outside 0 to 1; using 1 (opaque)",
                at.key, mtl.name
            ));
            1.0
        }
        None => 1.0,
    };
    Material {
        name: mtl.name.clone(),
        ka,
        kd,
        ks,
        shininess,
        emission,
        model: d.model,
        alpha,
        ..Material::default()
    }
}
