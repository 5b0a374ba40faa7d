//! The `[[lights]]` tables: ambient, directional, point and spot lights,
//! and their shadows (docs/scene-format.md, "Lights").

use glam::Vec3;

use crate::limits::{MAX_SHADOW_CUBE_FACE, MAX_SHADOW_SIDE};
use crate::model::{Light, Shadow, ShadowFilter};

use super::reader::{Field, Result, Table};

#[derive(Clone, Copy, PartialEq)]
enum LightType {
    Ambient,
    Directional,
    Point,
    Spot,
}

const LIGHT_TYPES: &[(&str, LightType)] = &[
    ("ambient", LightType::Ambient),
    ("directional", LightType::Directional),
    ("point", LightType::Point),
    ("spot", LightType::Spot),
];
const AMBIENT_KEYS: &[&str] = &["type", "color", "intensity"];
const DIRECTIONAL_KEYS: &[&str] = &[
    "type",
    "direction",
    "color",
    "intensity",
    "shadows",
    "shadow_bias",
    "shadow_slope_bias",
    "shadow_filter",
    "shadow_kernel",
    "shadow_resolution",
    "shadow_box",
];
const POINT_KEYS: &[&str] = &[
    "type",
    "position",
    "color",
    "intensity",
    "attenuation",
    "shadows",
    "shadow_bias",
    "shadow_slope_bias",
    "shadow_filter",
    "shadow_kernel",
    "shadow_resolution",
];
const SPOT_KEYS: &[&str] = &[
    "type",
    "position",
    "direction",
    "color",
    "intensity",
    "attenuation",
    "inner_angle",
    "outer_angle",
    "shadows",
    "shadow_bias",
    "shadow_slope_bias",
    "shadow_filter",
    "shadow_kernel",
    "shadow_resolution",
];
/// The keys of a light's shadows, `shadows` first.
const SHADOW_KEYS: &[&str] = &[
    "shadows",
    "shadow_bias",
    "shadow_slope_bias",
    "shadow_filter",
    "shadow_kernel",
    "shadow_resolution",
    "shadow_box",
];
const SHADOW_FILTERS: &[(&str, ShadowFilter)] =
    &[("hard", ShadowFilter::Hard), ("pcf", ShadowFilter::Pcf)];

/// One `[[lights]]` table.
pub(super) fn light(f: Field<'_>) -> Result<Light> {
    // The type decides the other keys, so it is read first.
    let type_entry = match &f.node.value {
        super::tree::Value::Table(entries) => entries.iter().find(|e| e.key == "type"),
        _ => None,
    };
    let kind = match type_entry {
        Some(e) => Field {
            ctx: f.ctx,
            node: &e.node,
            path: &super::reader::child_path(f.path, "type"),
        }
        .choice(LIGHT_TYPES)?,
        None => {
            // Report a misspelt key (such as "typ") before the missing type.
            let all = [
                "type",
                "color",
                "intensity",
                "direction",
                "position",
                "attenuation",
                "inner_angle",
                "outer_angle",
            ]
            .into_iter()
            .chain(SHADOW_KEYS.iter().copied())
            .collect::<Vec<_>>();
            return Err(f
                .table(&all)?
                .missing("type", " (ambient, directional, point or spot)"));
        }
    };
    let (keys, name) = match kind {
        LightType::Ambient => (AMBIENT_KEYS, "an ambient light"),
        LightType::Directional => (DIRECTIONAL_KEYS, "a directional light"),
        LightType::Point => (POINT_KEYS, "a point light"),
        LightType::Spot => (SPOT_KEYS, "a spot light"),
    };
    let t = f.table_described(keys, name)?;
    let color = t.opt("color", |f| f.color())?.unwrap_or(Vec3::ONE);
    let intensity = t
        .opt("intensity", |f| f.f32_where(|v| v >= 0.0, "must be ≥ 0"))?
        .unwrap_or(1.0);
    let color = color * intensity;
    if !color.is_finite() {
        let at = t.get("intensity").or_else(|| t.get("color"));
        let msg = "color × intensity overflows a 32-bit float";
        return Err(match at {
            Some(a) => a.field().error(msg),
            None => t.error(msg),
        });
    }
    Ok(match kind {
        LightType::Ambient => Light::Ambient { color },
        LightType::Directional => Light::Directional {
            direction: t.require("direction")?.field().direction()?,
            color,
            shadow: shadow(&t, false)?,
        },
        LightType::Point | LightType::Spot => {
            let position = t.require("position")?.field().vec3()?;
            let attenuation = match t.get("attenuation") {
                Some(a) => {
                    let a = a.field();
                    let v = a.numbers(3, "an array of 3 numbers (constant, linear, quadratic)")?;
                    if v.iter().any(|x| *x < 0.0) || v.iter().all(|x| *x == 0.0) {
                        return Err(a.error(format!(
                            "must be ≥ 0 and not all zero, found {}",
                            a.source()
                        )));
                    }
                    [v[0], v[1], v[2]]
                }
                None => [1.0, 0.0, 0.0],
            };
            if kind == LightType::Point {
                Light::Point {
                    position,
                    color,
                    attenuation,
                    shadow: shadow(&t, true)?,
                }
            } else {
                let direction = t.require("direction")?.field().direction()?;
                let outer_deg = t
                    .opt("outer_angle", |f| {
                        f.f32_where(|v| v > 0.0 && v <= 90.0, "must be > 0 and ≤ 90 degrees")
                    })?
                    .unwrap_or(45.0);
                let inner_deg = match t.get("inner_angle") {
                    Some(i) => {
                        let f = i.field();
                        f.f32_where(
                            |v| (0.0..outer_deg).contains(&v),
                            &format!("must be ≥ 0 and less than outer_angle ({outer_deg})"),
                        )?
                    }
                    None => 0.0,
                };
                Light::Spot {
                    position,
                    direction,
                    color,
                    attenuation,
                    inner_deg,
                    outer_deg,
                    shadow: shadow(&t, true)?,
                }
            }
        }
    })
}

/// The shadow keys of a light table: `None` unless `shadows = true`. The
/// other `shadow_*` keys are read (and checked) whenever given, but need a
/// `shadows` key beside them: `shadows = false` keeps them while shadows
/// are off, and without either they would silently do nothing.
fn shadow(t: &Table<'_>, cube: bool) -> Result<Option<Shadow>> {
    let on = t.opt("shadows", |f| f.bool())?;
    if on.is_none() {
        if let Some(k) = SHADOW_KEYS[1..].iter().find_map(|k| t.get(k)) {
            return Err(k.field().error(
                "has no effect without \"shadows = true\" in the same light (write shadows = false to keep it while shadows are off)",
            ));
        }
    }
    let d = Shadow::default();
    let bias = |key: &str, default: f32| {
        t.opt(key, |f| f.f32_where(|v| v >= 0.0, "must be ≥ 0 (texels)"))
            .map(|v| v.unwrap_or(default))
    };
    let max = if cube {
        MAX_SHADOW_CUBE_FACE
    } else {
        MAX_SHADOW_SIDE
    };
    let kernel = match t.get("shadow_kernel") {
        Some(k) => {
            let f = k.field();
            let v = f.u32_in(1, Shadow::MAX_KERNEL)?;
            if v % 2 == 0 {
                return Err(f.error(format!(
                    "must be odd (the box is centred on the point), found {v}"
                )));
            }
            v
        }
        None => d.kernel,
    };
    let bounds = match t.get("shadow_box") {
        Some(b) => {
            let f = b.field();
            let bt = f.table(&["min", "max"])?;
            let lo: Vec3 = bt.require("min")?.field().vec3()?;
            let hi_field = bt.require("max")?;
            let hi = hi_field.field().vec3()?;
            if !lo.cmple(hi).all() {
                return Err(hi_field.field().error(format!(
                    "must be ≥ min in every component, found max {hi} and min {lo}"
                )));
            }
            Some((lo, hi))
        }
        None => None,
    };
    let s = Shadow {
        bias: bias("shadow_bias", d.bias)?,
        slope_bias: bias("shadow_slope_bias", d.slope_bias)?,
        filter: t
            .opt("shadow_filter", |f| f.choice(SHADOW_FILTERS))?
            .unwrap_or(d.filter),
        kernel,
        resolution: t
            .opt("shadow_resolution", |f| f.u32_in(1, max))?
            .unwrap_or(0),
        bounds,
    };
    Ok(if on == Some(true) { Some(s) } else { None })
}
