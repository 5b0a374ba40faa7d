//! A [`PixelTrace`] as text: sections in the order the renderer worked,
//! one value a line, the name left, the numbers aligned, the formula
//! beside them (docs/trace.md shows an example).

use std::fmt::Write;

use super::surface::{LitTrace, LookupTrace, SurfaceTrace};
use super::{FragmentTrace, PixelTrace, SampleTrace};

/// Width of the name column.
const NAME: usize = 24;

struct Out {
    s: String,
    indent: usize,
}

impl Out {
    fn head(&mut self, title: &str) {
        let _ = writeln!(self.s, "{:w$}{title}", "", w = self.indent);
    }

    /// `name  value  formula`.
    fn line(&mut self, name: &str, value: String, formula: &str) {
        let pad = NAME.saturating_sub(self.indent);
        let _ = write!(self.s, "{:w$}{name:<pad$} {value}", "", w = self.indent);
        if !formula.is_empty() {
            let _ = write!(self.s, "   {formula}");
        }
        self.s.push('\n');
    }

    fn nest<R>(&mut self, f: impl FnOnce(&mut Out) -> R) -> R {
        self.indent += 2;
        let r = f(self);
        self.indent -= 2;
        r
    }
}

/// A number as the trace prints it: six significant digits.
fn n(v: f32) -> String {
    fmt_f64(v as f64)
}

fn fmt_f64(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-4..1e6).contains(&a) {
        let digits = (5 - crate::math::log10(a).floor() as i32).clamp(0, 9) as usize;
        let s = format!("{v:.digits$}");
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
    } else {
        format!("{v:.5e}")
    }
}

fn v3(v: [f32; 3]) -> String {
    format!("({}, {}, {})", n(v[0]), n(v[1]), n(v[2]))
}

fn v2(v: [f32; 2]) -> String {
    format!("({}, {})", n(v[0]), n(v[1]))
}

fn v4(v: [f32; 4]) -> String {
    format!("({}, {}, {}, {})", n(v[0]), n(v[1]), n(v[2]), n(v[3]))
}

fn d3(v: [f64; 3]) -> String {
    format!("({}, {}, {})", fmt_f64(v[0]), fmt_f64(v[1]), fmt_f64(v[2]))
}

pub(super) fn render(t: &PixelTrace) -> String {
    let mut o = Out {
        s: String::new(),
        indent: 0,
    };
    pixel(&mut o, t);
    o.s
}

fn pixel(o: &mut Out, t: &PixelTrace) {
    o.head(&format!(
        "pixel ({}, {}) of a {}×{} frame",
        t.pixel[0], t.pixel[1], t.size[0], t.size[1]
    ));
    if !t.subpixels.is_empty() {
        let k = (t.subpixels.len() as f64).sqrt() as usize;
        o.head(&format!(
            "supersample = {k}: the mean of {k}×{k} pixels of the {}×{} frame",
            t.size[0] as usize * k,
            t.size[1] as usize * k
        ));
        for s in &t.subpixels {
            o.nest(|o| pixel(o, s));
        }
        o.line("mean", v4(t.linear), "Σ rows (Σ pixels) × 1/k²");
    } else {
        visibility(o, &t.samples);
        for (i, f) in t.fragments.iter().enumerate() {
            fragment(o, i, t.fragments.len(), f);
        }
        if t.fragments.len() > 1 {
            o.line("resolved", v4(t.resolved), "Σ (samples_f / samples) · c_f");
        }
        for l in &t.layers {
            o.head(&format!(
                "blended layer: object {}{}",
                l.object,
                l.triangle
                    .map(|t| format!(", triangle {t}"))
                    .unwrap_or_default()
            ));
            o.nest(|o| {
                visibility(o, &l.samples);
                for (i, f) in l.fragments.iter().enumerate() {
                    fragment(o, i, l.fragments.len(), f);
                    o.line(
                        "α",
                        n(l.alphas[i]),
                        "material α × diffuse map α (× samples share)",
                    );
                }
                o.line("Σ w α c", v3(l.premultiplied), "");
                o.line("Σ w α", n(l.coverage), "");
                o.line("C", v4(l.result), "C ← Σ w α c + C (1 − Σ w α)");
            });
        }
    }
    o.head("display");
    o.nest(|o| {
        o.line("linear", v4(t.linear), "the frame's colour");
        o.line("exposure", n(t.display.exposure), "× 2^exposure");
        o.line("tone map", t.display.tone_map.clone(), "");
        o.line("mapped", v4(t.display.mapped), "");
        o.line("encoding", t.display.encoding.clone(), "");
        let b = t.display.bytes;
        o.line(
            "bytes",
            format!("{} {} {} {}", b[0], b[1], b[2], b[3]),
            "RGBA in the picture",
        );
    });
}

fn visibility(o: &mut Out, samples: &[SampleTrace]) {
    o.head(&format!(
        "visibility: {} sample{} (depth test \"less\", from 1)",
        samples.len(),
        if samples.len() == 1 { "" } else { "s" }
    ));
    o.nest(|o| {
        for (k, s) in samples.iter().enumerate() {
            let name = format!("sample {k} {}", v2(s.offset));
            if s.tests.is_empty() {
                o.line(&name, "no triangle covers it".into(), "");
                continue;
            }
            o.head(&name);
            o.nest(|o| {
                for t in &s.tests {
                    let outcome = match (t.nearer, t.kept) {
                        (false, _) => "hidden",
                        (true, Some(false)) => "nearer, cut out by its alpha",
                        (true, _) => "nearer: drawn",
                    };
                    o.line(
                        &format!("object {} triangle {}", t.object, t.triangle),
                        format!("z = {} vs {}", n(t.depth), n(t.against)),
                        outcome,
                    );
                }
            });
        }
    });
}

fn fragment(o: &mut Out, i: usize, of: usize, f: &FragmentTrace) {
    let title = match of {
        1 => "shading".to_string(),
        _ => format!(
            "fragment {i}: samples {:?}, weight {}",
            f.samples,
            n(f.weight)
        ),
    };
    o.head(&title);
    o.nest(|o| {
        if f.at != [0.0, 0.0] {
            o.line("shaded at", v2(f.at), "the covered samples' centroid");
        }
        match &f.surface {
            None => o.line("background", v4(f.color), "no surface"),
            Some(s) => surface(o, s),
        }
    });
}

fn surface(o: &mut Out, s: &SurfaceTrace) {
    o.line(
        "triangle",
        format!(
            "object {} '{}', triangle {}, polygon {}, material {}",
            s.object, s.object_name, s.triangle, s.polygon, s.material
        ),
        if s.back {
            "back face (normals flipped)"
        } else {
            "front face"
        },
    );
    for (k, v) in s.vertices.iter().enumerate() {
        o.head(&format!("corner {k}: vertex {}", v.index));
        o.nest(|o| {
            o.line("object", v3(v.object), "");
            o.line("world", v3(v.world), "world_from_object · p");
            o.line("normal", v3(v.normal), "(world_from_object⁻ᵀ · n) / |…|");
            o.line("clip", v4(v.clip), "clip_from_world · world");
            match v.window {
                Some(w) => o.line(
                    "window",
                    d3(w),
                    "((x/w+1)W/2, (1−y/w)H/2) snapped to 1/256, z/w·½+½",
                ),
                None => o.line("window", "behind the eye".into(), "w ≤ 0"),
            }
            if let Some(uv) = v.uv {
                o.line("uv", v2(uv), "");
            }
        });
    }
    if s.clipped {
        o.line(
            "clipped",
            "yes".into(),
            "the raster drew a piece cut by the near/far plane",
        );
    }
    if let Some(b) = s.screen_barycentrics {
        o.line(
            "screen barycentrics",
            d3(b),
            "edge functions / area, in the window",
        );
    }
    o.line(
        "barycentrics",
        v3(s.barycentrics),
        match s.interpolation.as_str() {
            "perspective" => "β_k = q_k / Σq, q_k = b_k / w_k (perspective-correct)",
            _ => "β_k = b_k (screen-linear)",
        },
    );
    o.line("depth", n(s.depth), "window z at the point");
    for t in &s.textures {
        lookup(o, t);
    }
    if let Some(b) = &s.perturbed {
        o.head("bump / normal map");
        o.nest(|o| {
            o.line("N (interpolated)", v3(b.before), "");
            if let Some(uv) = b.bump_uv {
                o.line("bump (u, v)", v2(uv), "");
            }
            if let Some(h) = b.heights {
                o.line(
                    "h",
                    format!("{} {} {}", n(h[0]), n(h[1]), n(h[2])),
                    "h(u, v), h(u + 1 texel, v), h(u, v + 1 texel)",
                );
            }
            if let Some([du, dv]) = b.slopes {
                o.line(
                    "h_u, h_v",
                    format!("{} {}", n(du), n(dv)),
                    "forward differences per texel",
                );
            }
            if let (Some(k), Some(space)) = (b.strength, &b.space) {
                o.line("strength", n(k), &format!("{space} space"));
            }
            if let (Some(pu), Some(pv)) = (b.p_u, b.p_v) {
                o.line("P_u", v3(pu), "∂P/∂u (world)");
                o.line("P_v", v3(pv), "∂P/∂v (world)");
            }
            if let Some([t, bt]) = b.tangent {
                o.line("tangent", v3(t), "");
                o.line("bitangent", v3(bt), "");
            }
            if let Some(c) = b.texel {
                o.line("normal map texel", v4(c), "");
            }
            if let Some(t) = b.tangent_normal {
                o.line("tangent-space N", v3(t), "(2c − 1) with x, y × scale");
            }
            let rule = match b.space.as_deref() {
                Some("surface") => "N + k|N|(N̂×P_v·h_u·W − N̂×P_u·h_v·H)/|P_u×P_v|",
                Some(_) => "N − k|N|(T·h_u + B·h_v)",
                None => "T·t.x + B·t.y + N̂·t.z, normalised",
            };
            o.line("N (perturbed)", v3(b.after), rule);
        });
    }
    if let Some(c) = &s.constant {
        o.head("constant shading: the model once at the polygon's centroid, its Newell normal");
        o.nest(|o| lit(o, &c.lit));
    }
    if let Some(g) = &s.gouraud {
        o.head("Gouraud shading: the model at each corner, then interpolated");
        o.nest(|o| {
            for (k, c) in g.vertices.iter().enumerate() {
                o.head(&format!("corner {k}"));
                o.nest(|o| lit(o, c));
            }
            o.line("D (interpolated)", v3(g.diffuse), "Σ β_k D_k");
            o.line("S (interpolated)", v3(g.specular), "Σ β_k S_k");
            if let Some(l) = &g.scanline {
                o.head(&format!(
                    "the scanline form (y = {}, x = {}), I = D + S:",
                    fmt_f64(l.y),
                    fmt_f64(l.x)
                ));
                o.nest(|o| {
                    for (name, e) in [("Ia", &l.a), ("Ib", &l.b)] {
                        o.line(
                            name,
                            d3(e.i),
                            &format!(
                                "at x = {} on edge {}–{}: (y − y2)/(y1 − y2)·I1 + (y1 − y)/(y1 − y2)·I2, y1 = {}, y2 = {}",
                                fmt_f64(e.x),
                                e.edge[0],
                                e.edge[1],
                                fmt_f64(e.y1),
                                fmt_f64(e.y2)
                            ),
                        );
                    }
                    o.line("Ip", d3(l.ip), "(xb − x)/(xb − xa)·Ia + (x − xa)/(xb − xa)·Ib");
                    o.line("renderer", v3(l.renderer), "Σ β_k I_k (equal for screen-linear interpolation)");
                });
            }
        });
    }
    if let Some(p) = &s.phong {
        o.head("Phong shading: the model at the pixel, the normal interpolated and renormalised");
        o.nest(|o| lit(o, p));
    }
    if let Some(r) = &s.reflection {
        o.head("reflection");
        o.nest(|o| {
            o.line("R", v3(r.direction), "2(N·V)N − V");
            o.line("environment", r.environment.clone(), "");
            if let Some(f) = &r.face {
                o.line("cube face", f.clone(), "the dominant axis of R");
            }
            if let Some(uv) = r.face_uv {
                o.line("face (u, v)", v2(uv), "");
            }
            if let Some(l) = r.lambda {
                o.line("λ", n(l), "");
            }
            o.line("E", v3(r.color), "filtered");
            o.line("ρ", v3(r.reflectivity), &format!("combine: {}", r.combine));
        });
    }
    o.line("colour", v3(s.color), &s.combine);
}

fn lit(o: &mut Out, l: &LitTrace) {
    o.line("P", v3(l.point), "");
    if let Some(i) = l.interpolated {
        o.line("N (interpolated)", v3(i), "Σ β_k N_k");
    }
    o.line("N", v3(l.normal), "unit");
    o.line("V", v3(l.v), "normalize(E − P)");
    o.line("emission", v3(l.emission), "ke");
    o.line("ambient", v3(l.ambient), "ka·Ia");
    for t in &l.lights {
        o.head(&format!("light {} ({})", t.light, t.kind));
        o.nest(|o| {
            o.line("L", v3(t.l), "towards the light");
            if t.attenuation != 1.0 {
                o.line("att", n(t.attenuation), "1 / (c + l·d + q·d²)");
            }
            if t.cone != 1.0 {
                o.line("cone", n(t.cone), "smoothstep of the spot's cone");
            }
            o.line("N·L", n(t.n_dot_l), "");
            if t.visibility != 1.0 {
                o.line(
                    "shadow",
                    n(t.visibility),
                    "fraction of the light reaching P",
                );
            }
            o.line("Il", v3(t.il), "colour × att × cone × shadow");
            let (vector, rule, name) = match l.model.as_str() {
                "blinn" => ("H", "normalize(L + V)", "N·H"),
                _ => ("R", "2(N·L)N − L", "R·V"),
            };
            if t.n_dot_l > 0.0 {
                o.line(vector, v3(t.r_or_h), rule);
            }
            o.line(name, n(t.s), "");
            o.line("diffuse", v3(t.diffuse), "kd·Il·max(N·L, 0)");
            o.line(
                "specular",
                v3(t.specular),
                &format!("ks·Il·max({name}, 0)^n, n = {}", n(l.shininess)),
            );
        });
    }
    o.line("D", v3(l.diffuse), "ke + ka·Ia + Σ diffuse");
    o.line("S", v3(l.specular), "Σ specular");
}

fn lookup(o: &mut Out, t: &LookupTrace) {
    o.head(&format!("{} map ({})", t.map, t.coords));
    o.nest(|o| {
        if let Some([p, nrm]) = t.object_point {
            o.line("object point P", v3(p), "Σ β_k p_k (object space)");
            o.line("object normal N", v3(nrm), "Σ β_k n_k");
        }
        if let Some(r) = &t.ray {
            o.line("O-mapping ray", r.clone(), "");
        }
        if let Some(q) = t.surface_point {
            let face = match t.face {
                Some(f) => format!(
                    ", box face {}",
                    ["+x", "-x", "+y", "-y", "+z", "-z"][f as usize % 6]
                ),
                None => String::new(),
            };
            o.line(
                "S-surface point",
                v3(q),
                &format!("where the ray meets the surface{face}"),
            );
        }
        if let Some(uv) = t.surface_uv {
            o.line("S-map (u, v)", v2(uv), "before the map's scale and offset");
        }
        if t.miss {
            o.line(
                "miss",
                v3(t.color),
                "the mapping finds no point: the miss colour",
            );
            return;
        }
        o.line("(u, v)", v2(t.uv), "");
        o.line("∂(u,v)/∂x", v2(t.duv_dx), "");
        o.line("∂(u,v)/∂y", v2(t.duv_dy), "");
        o.line("ρ", v2(t.rho), "|∂(u,v)/∂x·(W,H)|, |∂(u,v)/∂y·(W,H)|");
        o.line("λ", n(t.lambda), "log2 max(ρx, ρy) + bias");
        o.line("filter", t.filter.clone(), "");
        if let Some((count, l, _)) = &t.probes {
            o.line(
                "probes",
                format!("{count} at λ′ = {}", n(*l)),
                "trilinear, along the major axis",
            );
        }
        if let Some((a, b, ell)) = t.ellipse {
            o.line(
                "ellipse",
                format!("{} and {}", v2(a), v2(b)),
                "axes in level-0 texels",
            );
            o.line("ℓ", n(ell), "log2 |minor| + bias");
        }
        for l in &t.levels {
            o.line(
                &format!("level {}", l.level),
                format!("{}×{}", l.size[0], l.size[1]),
                &format!("weight {}", n(l.weight)),
            );
            o.nest(|o| {
                for x in &l.texels {
                    o.line(
                        &format!("texel ({}, {})", x.at[0], x.at[1]),
                        v4(x.texel),
                        &format!("weight {}", n(x.weight)),
                    );
                }
            });
        }
        o.line("filtered", v3(t.color), "");
    });
}
