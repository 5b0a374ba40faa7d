//! The key tables of docs/scene-format.md against the loader (issue 13 §1):
//! every default a table states is what the loader takes when the key is
//! left out, and every range it states is where the loader's accepting
//! ends.
//!
//! - A **default** is checked by loading a small scene (the row's section's
//!   context below) twice, once with `key = <the default>` and once
//!   without the key, and comparing the loaded scenes (their `Debug` text,
//!   with each shadow map's "0 = the light's default" resolution resolved,
//!   and the `texture_limits`, which the description keeps and the scene
//!   does not). A `*required*` key is checked by leaving it out: the load
//!   must fail naming it. A default written in words is either translated
//!   into a value here ([`PROSE`]) or listed as skipped with its reason; a
//!   row the test can read in neither way fails it.
//! - A **range** (`integer 1 – 8`, `number in (0, 180)`, `number ≥ 0`,
//!   `1, 2, 4, 8 or 16`, `0 < outer ≤ 90`) is checked at its ends (accepted,
//!   or refused for an open end) and just outside them (refused, by an error
//!   that names the key): an end must load, meshes and textures made (but
//!   for the few in [`PARSE_ONLY`]), and a value outside must be refused by
//!   [`scene_file::parse`], which checks every key without building the
//!   meshes. Ranges written otherwise are checked case by case
//!   ([`SPECIAL_RANGES`]); a type that looks like a range and is in neither
//!   form fails the test.
//!
//! Every section with a key table needs a context in [`CONTEXTS`], and
//! every table of the file must be of a kind the test knows, so a new table
//! or section fails the test until it is checked here.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use gloss::scene_file::{self, Format};
use gloss::Light;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The scenes are read as if in this folder, which has `checker.png`.
fn scene_path() -> PathBuf {
    root().join("crates/gloss/tests/data/scenes/docs-defaults.toml")
}

const LIGHT_TYPES: &[&str] = &["ambient", "directional", "point", "spot"];

/// A section's context scenes: (variant, scene).
type Variants = &'static [(&'static str, &'static str)];

/// Per section heading of docs/scene-format.md: the key path of its keys'
/// errors and the scene(s) its keys are checked in, the row's `key = value`
/// line in place of `KEY` (a line of the same key is dropped from the
/// context). The lights' variants are named by light type (the table's
/// `lights` column picks them); the textures' `image` and `procedural`
/// variants are picked by "*image only*" and "*procedural only*" in the
/// row's meaning, both otherwise.
const CONTEXTS: &[(&str, &str, Variants)] = &[
    ("`[render]` — the frame", "render.", &[("", "[render]\nKEY\n")]),
    ("`[camera]` — a look-at camera", "camera.", &[("", "[camera]\nKEY\n")]),
    (
        "`[[lights]]` — light sources",
        "lights[0].",
        &[
            ("ambient", "[[lights]]\ntype = \"ambient\"\nKEY\n"),
            (
                "directional",
                "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nKEY\n",
            ),
            (
                "point",
                "[[lights]]\ntype = \"point\"\nposition = [0, 2, 0]\nKEY\n",
            ),
            (
                "spot",
                "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nKEY\n",
            ),
        ],
    ),
    (
        "`[[objects]]` — things to draw",
        "objects[0].",
        &[("", "[[objects]]\nmesh = { shape = \"cube\" }\nKEY\n")],
    ),
    (
        "`mesh` — a file or a built-in shape",
        "objects[0].mesh.",
        // SHAPE: the row's shape.
        &[("", "[[objects]]\n[objects.mesh]\nshape = SHAPE\nKEY\n")],
    ),
    (
        "`transform` — placement",
        "objects[0].transform.",
        &[(
            "",
            "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.transform]\nKEY\n",
        )],
    ),
    (
        "`material` — the surface",
        "objects[0].material.",
        &[(
            "",
            "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.material]\nKEY\n",
        )],
    ),
    (
        "Textures",
        "objects[0].texture.",
        &[
            (
                "procedural",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.texture]\nprocedural = \"checker\"\nsize = 4\nKEY\n",
            ),
            (
                "image",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.texture]\nimage = \"checker.png\"\nKEY\n",
            ),
        ],
    ),
    (
        "`mapping` — two-part mapping",
        "objects[0].texture.mapping.",
        &[(
            "",
            "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.texture]\nprocedural = \"checker\"\nsize = 4\n\
             [objects.texture.mapping]\nsurface = \"sphere\"\nKEY\n",
        )],
    ),
    (
        "Texture limits",
        "render.texture_limits.",
        &[("", "[render.texture_limits]\nKEY\n")],
    ),
    (
        "`bump` — bump mapping",
        "objects[0].bump.",
        &[
            (
                "procedural",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.bump]\nprocedural = \"lecture_bump\"\nsize = 4\nKEY\n",
            ),
            (
                "image",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.bump]\nimage = \"checker.png\"\nKEY\n",
            ),
        ],
    ),
    (
        "`normal_map` — normal mapping",
        "objects[0].normal_map.",
        &[
            (
                "procedural",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.normal_map]\nprocedural = \"checker\"\nsize = 4\nKEY\n",
            ),
            (
                "image",
                "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.normal_map]\nimage = \"checker.png\"\nKEY\n",
            ),
        ],
    ),
    (
        "`reflection` — environment mapping",
        "objects[0].reflection.",
        &[(
            "",
            "[[objects]]\nmesh = { shape = \"cube\" }\n[objects.reflection]\nenvironment = \"scene\"\nKEY\n",
        )],
    ),
];

/// Keys that need more in their context: (section, key, lines that replace
/// the context's lines of the same key, or are added before `KEY`).
const KEY_CONTEXTS: &[(&str, &str, &str)] = &[
    // Only an orthographic camera has a height.
    (
        "`[camera]` — a look-at camera",
        "height",
        "projection = \"orthographic\"",
    ),
    // The shadow keys need `shadows` beside them, and are kept only when on.
    ("`[[lights]]` — light sources", "shadows", "shadows = true"),
    (
        "`[[lights]]` — light sources",
        "shadow_bias",
        "shadows = true",
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_slope_bias",
        "shadows = true",
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_filter",
        "shadows = true",
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_kernel",
        "shadows = true",
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_resolution",
        "shadows = true",
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_box",
        "shadows = true",
    ),
    // alpha_cutoff is the mask's threshold.
    (
        "`[[objects]]` — things to draw",
        "alpha_cutoff",
        "alpha_mode = \"mask\"",
    ),
    // Only a box mapping blends.
    ("`mapping` — two-part mapping", "blend", "surface = \"box\""),
];

/// What a default written in words means: the default cell as the docs
/// write it, and the value that says it in the row's context, or why no
/// value does.
enum Prose {
    /// This value, written, must load as the key left out does.
    Value(&'static str),
    /// The key is required in this key's context (given by [`KEY_CONTEXTS`]).
    Required,
    /// No written value is the default; why.
    Skip(&'static str),
}

const PROSE: &[(&str, &str, &str, Prose)] = &[
    (
        "`[render]` — the frame",
        "samples",
        "not set: 4 in `gloss render` and `gloss.render`, 1 through the library's `Renderer`",
        Prose::Skip("left out it is \"not chosen\" (0), which each caller resolves its own way; no written count is that (the command's 4 is checked against `gloss render --help` below)"),
    ),
    (
        "`[render]` — the frame",
        "texture_limits",
        "see [Texture limits](#texture-limits)",
        Prose::Skip("a table whose keys' defaults are the rows of the Texture limits table, checked there"),
    ),
    (
        "`[render]` — the frame",
        "environment",
        "none",
        Prose::Skip("left out there is no environment; no written table is none"),
    ),
    (
        "`[camera]` — a look-at camera",
        "height",
        "—",
        Prose::Required,
    ),
    (
        "`[[lights]]` — light sources",
        "shadow_box",
        "the bounds of all objects",
        Prose::Skip("fitted to the objects when the shadow map is made; no written box is that in every scene"),
    ),
    (
        "`[[objects]]` — things to draw",
        "name",
        "the mesh file's stem, or the shape's name",
        Prose::Value("\"cube\""),
    ),
    (
        "`[[objects]]` — things to draw",
        "transform",
        "identity",
        Prose::Value("{ matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }"),
    ),
    (
        "`[[objects]]` — things to draw",
        "material",
        "from the mesh's MTL",
        Prose::Skip("the mesh file's own materials, whatever they are; no written table is that"),
    ),
    (
        "`[[objects]]` — things to draw",
        "crease_angle",
        "none (60 for `\"file\"` on a mesh without normals)",
        Prose::Skip("left out no vertex is split (60° only for \"file\" on a mesh without normals, which a shape never is); no written angle is none"),
    ),
    (
        "`[[objects]]` — things to draw",
        "texture",
        "from the mesh's MTL (`map_Kd`)",
        Prose::Skip("the mesh's MTL map, if any; no written table is that"),
    ),
    (
        "`[[objects]]` — things to draw",
        "specular_texture",
        "from the mesh's MTL (`map_Ks`)",
        Prose::Skip("the mesh's MTL map, if any; no written table is that"),
    ),
    (
        "`[[objects]]` — things to draw",
        "bump",
        "from the mesh's MTL (`bump`)",
        Prose::Skip("the mesh's MTL map, if any; no written table is that"),
    ),
    (
        "`[[objects]]` — things to draw",
        "normal_map",
        "from the mesh's MTL (`norm`)",
        Prose::Skip("the mesh's MTL map, if any; no written table is that"),
    ),
    (
        "`[[objects]]` — things to draw",
        "reflection",
        "none",
        Prose::Skip("left out nothing is reflected; no written table is none"),
    ),
    (
        "`[[objects]]` — things to draw",
        "alpha_mode",
        "the mesh's (a glTF material's `alphaMode`; else opaque)",
        // A cube's materials have no alpha mode of their own.
        Prose::Value("\"opaque\""),
    ),
    (
        "`material` — the surface",
        "name",
        "the object entry's `name` (its default above; for a glTF file the entry's name, not the `<name>/<mesh>` of its objects)",
        Prose::Value("\"cube\""),
    ),
    (
        "Textures",
        "image",
        "—",
        Prose::Skip("give exactly one of image and procedural: neither has a default"),
    ),
    (
        "Textures",
        "procedural",
        "—",
        Prose::Skip("give exactly one of image and procedural: neither has a default"),
    ),
    (
        "Textures",
        "params",
        "the pattern's defaults",
        Prose::Skip("each pattern's own parameters (gloss::procedural), not stated in this file"),
    ),
    (
        "`mapping` — two-part mapping",
        "centre",
        "fitted",
        Prose::Skip("fitted to the mesh's bounds"),
    ),
    (
        "`mapping` — two-part mapping",
        "axes",
        "the object's axes",
        Prose::Value("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]"),
    ),
    (
        "`mapping` — two-part mapping",
        "size",
        "fitted",
        Prose::Skip("fitted to the mesh's bounds"),
    ),
];

/// Values with whether each is accepted.
type Cases = &'static [(&'static str, bool)];

/// Ranges the range reader does not read, with their cases: (section, key,
/// the type cell as the docs write it, [(value, accepted)]).
const SPECIAL_RANGES: &[(&str, &str, &str, Cases)] = &[
    (
        "`[[lights]]` — light sources",
        "attenuation",
        "`[c, l, q]`, each ≥ 0, not all 0",
        &[
            ("[0, 0, 1]", true),
            ("[1, 0, 0]", true),
            ("[-0.001, 0, 1]", false),
            ("[1, 0, -0.001]", false),
            ("[0, 0, 0]", false),
        ],
    ),
    (
        "`[[lights]]` — light sources",
        "inner_angle",
        "degrees, 0 ≤ inner < outer",
        // outer_angle left at its default, 45.
        &[
            ("0", true),
            ("44.99", true),
            ("-0.001", false),
            ("45", false),
        ],
    ),
    (
        "Textures",
        "size",
        "integer or `[width, height]`, 1 – 16384 per side and at most 2^26 texels",
        &[
            ("1", true),
            ("0", false),
            ("[16384, 1]", true),
            ("[16385, 1]", false),
            ("[1, 16384]", true),
            ("[1, 0]", false),
            // 2^28 texels.
            ("16384", false),
        ],
    ),
    (
        "`transform` — placement",
        "scale",
        "number or vec3, no component 0",
        &[
            ("-1", true),
            ("[1, -2, 0.001]", true),
            ("0", false),
            ("[1, 0, 1]", false),
        ],
    ),
];

/// Range ends too big to make in a test, accepted by [`scene_file::parse`]
/// alone: (section, key, value, why).
const PARSE_ONLY: &[(&str, &str, &str, &str)] = &[(
    "`mesh` — a file or a built-in shape",
    "subdivisions",
    "4096",
    "a plane of 4096² quads is 33 million triangles",
)];

/// A markdown table: the heading it is under, its first line, its header
/// cells and its rows (line, cells).
struct MdTable {
    section: String,
    line: usize,
    header: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner
        .replace("\\|", "\u{1}")
        .split('|')
        .map(|c| c.trim().replace('\u{1}', "|"))
        .collect()
}

/// The tables of a markdown text, outside fenced blocks.
fn tables(text: &str) -> Vec<MdTable> {
    let mut out: Vec<MdTable> = Vec::new();
    let (mut section, mut fenced, mut in_table) = (String::new(), false, false);
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        if line.starts_with('#') {
            section = line.trim_start_matches('#').trim().to_string();
        }
        if !line.trim_start().starts_with('|') {
            in_table = false;
            continue;
        }
        let c = cells(line);
        if !in_table {
            out.push(MdTable {
                section: section.clone(),
                line: n + 1,
                header: c,
                rows: Vec::new(),
            });
            in_table = true;
        } else if !c.iter().all(|c| c.chars().all(|ch| ch == '-' || ch == ':')) {
            out.last_mut().unwrap().rows.push((n + 1, c));
        }
    }
    out
}

/// The text of the first code span of `s`, if `s` is one code span
/// (optionally bold) followed by nothing or by a parenthesis in words.
fn one_code(s: &str) -> Option<String> {
    let s = s.replace("**", "");
    let s = s.trim();
    let rest = s.strip_prefix('`')?;
    let end = rest.find('`')?;
    let after = rest[end + 1..].trim();
    let plain = after.is_empty()
        || (after.starts_with('(') && after.ends_with(')') && !after.contains('`'));
    plain.then(|| rest[..end].to_string())
}

/// `A (x, y), B (z)` → [(A, [x, y]), (B, [z])] where x, y, z are light
/// types; any other cell is one part for every light.
fn per_light(cell: &str) -> Vec<(String, Vec<String>)> {
    let all = || LIGHT_TYPES.iter().map(|s| s.to_string()).collect();
    let mut out = Vec::new();
    let mut rest = cell.trim();
    while let Some(open) = rest.find(" (") {
        let Some(close) = rest[open..].find(')').map(|c| c + open) else {
            break;
        };
        let names: Vec<String> = rest[open + 2..close]
            .split(", ")
            .map(str::to_string)
            .collect();
        if !names.iter().all(|n| LIGHT_TYPES.contains(&n.as_str())) {
            break;
        }
        out.push((rest[..open].trim().to_string(), names));
        rest = rest[close + 1..].trim_start_matches(',').trim();
        if rest.is_empty() {
            return out;
        }
    }
    vec![(cell.to_string(), all())]
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Bound {
    Incl(f64),
    Excl(f64),
}

#[derive(Clone, Debug, PartialEq)]
enum Range {
    /// A numeric interval.
    Interval {
        lo: Option<Bound>,
        hi: Option<Bound>,
        integer: bool,
        odd: bool,
    },
    /// A set of integers.
    Set(Vec<i64>),
}

fn number(s: &str) -> Option<f64> {
    s.trim_matches(|c: char| c.is_whitespace() || ":,()".contains(c))
        .parse()
        .ok()
}

/// Whether a type cell speaks of a range.
fn looks_like_range(t: &str) -> bool {
    ["–", "≥", "≤", "<", ">", "in [", "in ("]
        .iter()
        .any(|m| t.contains(m))
}

/// The range a type cell states, in one of the forms of the module's doc.
fn range(cell: &str) -> Option<Range> {
    let t = cell.replace('`', "").replace('−', "-");
    let integer_word = t.contains("integer");
    let odd = t.contains("odd");
    let interval = |lo, hi, integer| {
        Some(Range::Interval {
            lo,
            hi,
            integer,
            odd,
        })
    };
    // `1, 2, 4, 8 or 16`
    if let Some((a, b)) = t.split_once(" or ") {
        let mut set: Option<Vec<i64>> = a.split(", ").map(|x| x.trim().parse().ok()).collect();
        if let (Some(s), Ok(last)) = (&mut set, b.trim().parse::<i64>()) {
            s.push(last);
            return Some(Range::Set(s.clone()));
        }
    }
    // `in [a, b]`, `in (a, b)`, …
    for open in ["in [", "in ("] {
        if let Some(at) = t.find(open) {
            let body = &t[at + open.len()..];
            let close = body.find([']', ')'])?;
            let (a, b) = body[..close].split_once(',')?;
            let (a, b) = (number(a)?, number(b)?);
            let lo = if open.ends_with('[') {
                Bound::Incl(a)
            } else {
                Bound::Excl(a)
            };
            let hi = if body[close..].starts_with(']') {
                Bound::Incl(b)
            } else {
                Bound::Excl(b)
            };
            return interval(Some(lo), Some(hi), integer_word);
        }
    }
    let words: Vec<&str> = t.split_whitespace().collect();
    // `a < name ≤ b`
    for w in words.windows(5) {
        let bound = |op: &str, v: f64| match op {
            "<" => Some(Bound::Excl(v)),
            "≤" => Some(Bound::Incl(v)),
            _ => None,
        };
        if let (Some(a), Some(b)) = (number(w[0]), number(w[4])) {
            if let (Some(lo), Some(hi)) = (bound(w[1], a), bound(w[3], b)) {
                return interval(Some(lo), Some(hi), integer_word);
            }
        }
    }
    // `a – b`
    if let Some(at) = words.iter().position(|w| *w == "–") {
        let a = number(words.get(at.checked_sub(1)?)?)?;
        let b = number(words.get(at + 1)?)?;
        let integer =
            integer_word || (!t.contains("number") && a.fract() == 0.0 && b.fract() == 0.0);
        return interval(Some(Bound::Incl(a)), Some(Bound::Incl(b)), integer);
    }
    // `≥ a`, `> a`
    for (op, make) in [
        ("≥", Bound::Incl as fn(f64) -> Bound),
        (">", Bound::Excl as fn(f64) -> Bound),
    ] {
        if let Some(at) = words.iter().position(|w| *w == op) {
            let a = number(words.get(at + 1)?)?;
            return interval(Some(make(a)), None, integer_word);
        }
    }
    None
}

/// A number as a scene value.
fn write(v: f64, integer: bool) -> String {
    if integer || v.fract() == 0.0 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').to_string()
    }
}

/// The values to try for a range, each with whether it must be accepted.
fn cases(r: &Range) -> Vec<(String, bool)> {
    match r {
        Range::Set(s) => {
            let mut out: Vec<(String, bool)> = s.iter().map(|v| (v.to_string(), true)).collect();
            let (lo, hi) = (s[0], *s.last().unwrap());
            out.push(((lo - 1).to_string(), false));
            out.push(((hi + 1).to_string(), false));
            // The first integer between two members.
            if let Some(gap) = (lo..hi).find(|v| !s.contains(v)) {
                out.push((gap.to_string(), false));
            }
            out
        }
        Range::Interval {
            lo,
            hi,
            integer,
            odd,
        } => {
            let step = |v: f64| match (integer, odd) {
                (true, true) => 2.0,
                (true, false) => 1.0,
                _ => v.abs().max(1.0) * 1e-3,
            };
            let mut out = Vec::new();
            let mut ends = |b: &Option<Bound>, outward: f64| match *b {
                Some(Bound::Incl(v)) => {
                    out.push((write(v, *integer), true));
                    out.push((write(v + outward * step(v), *integer), false));
                }
                Some(Bound::Excl(v)) => {
                    out.push((write(v, *integer), false));
                    out.push((write(v - outward * step(v), *integer), true));
                }
                None => {}
            };
            ends(lo, -1.0);
            ends(hi, 1.0);
            if let (true, Some(Bound::Incl(v))) = (odd, lo) {
                out.push((write(v + 1.0, true), false));
            }
            out
        }
    }
}

/// A context scene with `line` for the key (`None`: the key left out).
fn scene(context: &str, key: &str, extra: Option<&str>, line: Option<&str>) -> String {
    let same_key = |l: &str, k: &str| l.split('=').next().is_some_and(|lk| lk.trim() == k);
    let mut lines: Vec<String> = context.lines().map(str::to_string).collect();
    if let Some(extra) = extra {
        for e in extra.lines() {
            let k = e.split('=').next().unwrap().trim();
            match lines.iter_mut().find(|l| same_key(l, k)) {
                Some(l) => *l = e.to_string(),
                None => {
                    let at = lines.iter().position(|l| l == "KEY").unwrap();
                    lines.insert(at, e.to_string());
                }
            }
        }
    }
    lines.retain(|l| !same_key(l, key));
    let mut text = String::new();
    for l in lines {
        if l == "KEY" {
            if let Some(line) = line {
                text.push_str(line);
                text.push('\n');
            }
        } else {
            text.push_str(&l);
            text.push('\n');
        }
    }
    text
}

/// A loaded scene as text to compare: its `Debug` with each shadow map's
/// resolution resolved (0 means the light's default), and the texture
/// limits (which the description keeps and the scene does not).
fn loaded(text: &str) -> Result<String, String> {
    let path = scene_path();
    let desc = scene_file::parse(text, Format::Toml, &path).map_err(|e| e.to_string())?;
    let mut l = scene_file::from_str(text, Format::Toml, &path).map_err(|e| e.to_string())?;
    for light in &mut l.scene.lights {
        let (shadow, cube) = match light {
            Light::Directional { shadow, .. } => (shadow, false),
            Light::Point { shadow, .. } | Light::Spot { shadow, .. } => (shadow, true),
            _ => continue,
        };
        if let Some(s) = shadow {
            s.resolution = s.resolution_or_default(cube);
        }
    }
    Ok(format!("{:?}\n{:?}", desc.texture_limits, l))
}

/// One key row of a table, read for checking.
struct Row<'a> {
    section: &'a str,
    line: usize,
    key: String,
    ty: String,
    default: Option<String>,
    lights: Option<String>,
    meaning: String,
}

/// What one run found.
#[derive(Default)]
struct Report {
    defaults: usize,
    /// Rows whose default (or requiredness) and range were checked.
    default_rows: usize,
    range_rows: usize,
    required: usize,
    ranges: usize,
    skipped: Vec<String>,
    failures: Vec<String>,
    used_prose: BTreeSet<(String, String)>,
    used_special: BTreeSet<(String, String)>,
    used_key_contexts: BTreeSet<(String, String)>,
    used_contexts: BTreeSet<String>,
    used_parse_only: BTreeSet<(String, String, String)>,
    /// (key, range) of every key table row, for the Limits table.
    ranges_by_key: Vec<(String, Range)>,
}

fn context_of(section: &str) -> Option<(&'static str, Variants)> {
    CONTEXTS
        .iter()
        .find(|(s, _, _)| *s == section)
        .map(|(_, p, v)| (*p, *v))
}

fn check_row(row: &Row<'_>, shape: Option<&str>, r: &mut Report) {
    let (defaults, ranges) = (r.defaults + r.required, r.ranges);
    check_row_in(row, shape, r);
    r.default_rows += usize::from(r.defaults + r.required > defaults);
    r.range_rows += usize::from(r.ranges > ranges);
}

fn check_row_in(row: &Row<'_>, shape: Option<&str>, r: &mut Report) {
    let at = format!("docs/scene-format.md:{}: {}", row.line, row.key);
    let Some((prefix, variants)) = context_of(row.section) else {
        r.failures.push(format!(
            "{at}: section \"{}\" has no context in CONTEXTS",
            row.section
        ));
        return;
    };
    r.used_contexts.insert(row.section.to_string());
    let extra = KEY_CONTEXTS
        .iter()
        .find(|(s, k, _)| *s == row.section && *k == row.key)
        .map(|(s, k, e)| {
            r.used_key_contexts.insert((s.to_string(), k.to_string()));
            *e
        });
    // The variants the row applies to, and per variant its default and type text.
    let parts_of = |cell: &str| -> Vec<(String, Vec<String>)> {
        match &row.lights {
            Some(_) => per_light(cell),
            None => vec![(cell.to_string(), Vec::new())],
        }
    };
    let applies: Vec<&(&str, &str)> = variants
        .iter()
        .filter(|(name, _)| match &row.lights {
            Some(l) => l == "all" || l.split(", ").any(|x| x == *name),
            None if row.meaning.contains("*image only*") => *name == "image",
            None if row.meaning.contains("*procedural only*") => *name == "procedural",
            None => true,
        })
        .collect();
    if applies.is_empty() {
        r.failures
            .push(format!("{at}: no context applies to the row"));
        return;
    }
    let pick = |parts: &[(String, Vec<String>)], variant: &str| -> Option<String> {
        parts
            .iter()
            .find(|(_, names)| names.is_empty() || names.iter().any(|n| n == variant))
            .map(|(t, _)| t.clone())
    };
    let shape_context = |c: &str| match shape {
        Some(s) => c.replace("SHAPE", &format!("\"{s}\"")),
        None => c.to_string(),
    };
    let key_path = format!("{prefix}{}", row.key);

    // Defaults.
    if let Some(default) = &row.default {
        let prose = PROSE
            .iter()
            .find(|(s, k, _, _)| *s == row.section && *k == row.key);
        if let Some((s, k, text, _)) = prose {
            r.used_prose.insert((s.to_string(), k.to_string()));
            if text != default {
                r.failures.push(format!(
                    "{at}: the default reads \"{default}\", PROSE says \"{text}\": look again at what it means"
                ));
                return;
            }
        }
        let parts = parts_of(default);
        for (variant, context) in &applies {
            let context = shape_context(context);
            let what = match prose.map(|p| &p.3) {
                Some(Prose::Skip(why)) => {
                    r.skipped
                        .push(format!("default of {key_path} ({default}): {why}"));
                    break;
                }
                Some(Prose::Value(v)) => Some(v.to_string()),
                Some(Prose::Required) => None,
                None => match pick(&parts, variant) {
                    Some(d) if d == "*required*" => None,
                    Some(d) => match one_code(&d) {
                        Some(v) => Some(v),
                        None => {
                            r.failures.push(format!(
                                "{at}: a default the test cannot read: \"{d}\" (add it to PROSE)"
                            ));
                            break;
                        }
                    },
                    None => {
                        r.failures.push(format!(
                            "{at}: the default \"{default}\" names no value for a {variant} light"
                        ));
                        continue;
                    }
                },
            };
            let without = scene(&context, &row.key, extra, None);
            match what {
                Some(value) => {
                    let with = scene(&context, &row.key, extra, Some(&format!("{} = {value}", row.key)));
                    match (loaded(&with), loaded(&without)) {
                        (Ok(a), Ok(b)) if a == b => r.defaults += 1,
                        (Ok(_), Ok(_)) => r.failures.push(format!(
                            "{at}: {key_path} = {value} (the documented default) loads differently from {key_path} left out{}",
                            if variant.is_empty() { String::new() } else { format!(" ({variant})") }
                        )),
                        (Err(e), _) => r.failures.push(format!(
                            "{at}: {key_path} = {value} (the documented default) is refused: {e}\n{with}"
                        )),
                        (_, Err(e)) => r.failures.push(format!(
                            "{at}: the context without {key_path} is refused: {e}\n{without}"
                        )),
                    }
                }
                None => match scene_file::parse(&without, Format::Toml, &scene_path()) {
                    Err(e) if e.to_string().contains(&format!("missing key \"{}\"", row.key)) => {
                        r.required += 1
                    }
                    Err(e) => r.failures.push(format!(
                        "{at}: {key_path} is documented as required; left out, the error does not say it is missing: {e}"
                    )),
                    Ok(_) => r.failures.push(format!(
                        "{at}: {key_path} is documented as required, but a scene without it loads"
                    )),
                },
            }
        }
    }

    // Ranges.
    let special = SPECIAL_RANGES
        .iter()
        .find(|(s, k, _, _)| *s == row.section && *k == row.key);
    let parts = parts_of(&row.ty);
    for (variant, context) in &applies {
        let context = shape_context(context);
        let mut tries: Vec<(String, bool)> = Vec::new();
        if let Some((s, k, text, list)) = special {
            r.used_special.insert((s.to_string(), k.to_string()));
            if *text != row.ty {
                r.failures.push(format!(
                    "{at}: the type reads \"{}\", SPECIAL_RANGES says \"{text}\": look again at its cases",
                    row.ty
                ));
                return;
            }
            tries.extend(list.iter().map(|(v, ok)| (v.to_string(), *ok)));
        } else {
            let Some(ty) = pick(&parts, variant) else {
                r.failures.push(format!(
                    "{at}: the type names no range for a {variant} light"
                ));
                continue;
            };
            match range(&ty) {
                Some(rg) => {
                    if !r
                        .ranges_by_key
                        .iter()
                        .any(|(k, x)| *k == row.key && *x == rg)
                    {
                        r.ranges_by_key.push((row.key.clone(), rg.clone()));
                    }
                    tries.extend(cases(&rg));
                }
                None if looks_like_range(&ty) => {
                    r.failures.push(format!(
                        "{at}: the type \"{ty}\" looks like a range the test cannot read (add it to SPECIAL_RANGES)"
                    ));
                    continue;
                }
                None => {}
            }
            // Stated constraints that are not intervals.
            if ty.contains("non-zero") {
                tries.push(("[0, 0, 0]".into(), false));
            }
            if ty == "colour" {
                tries.push(("0".into(), true));
                tries.push(("-0.001".into(), false));
                tries.push(("[1, -0.001, 1]".into(), false));
            }
        }
        for (value, ok) in tries {
            let text = scene(
                &context,
                &row.key,
                extra,
                Some(&format!("{} = {value}", row.key)),
            );
            // A value in the range must load (meshes and textures made); one
            // outside it is refused by the checks that need no mesh.
            let heavy = PARSE_ONLY
                .iter()
                .any(|(s, k, v, _)| *s == row.section && *k == row.key && *v == value);
            if heavy {
                r.used_parse_only
                    .insert((row.section.to_string(), row.key.clone(), value.clone()));
            }
            let got = match ok && !heavy {
                true => scene_file::from_str(&text, Format::Toml, &scene_path()).map(|_| ()),
                false => scene_file::parse(&text, Format::Toml, &scene_path()).map(|_| ()),
            };
            let label = if variant.is_empty() {
                String::new()
            } else {
                format!(" ({variant})")
            };
            match (got, ok) {
                (Ok(_), true) => r.ranges += 1,
                (Err(e), false) => {
                    let e = e.to_string();
                    if e.contains(&key_path) {
                        r.ranges += 1;
                    } else {
                        r.failures.push(format!(
                            "{at}: {key_path} = {value}{label} is refused, but the error does not name {key_path}: {e}"
                        ));
                    }
                }
                (Err(e), true) => r.failures.push(format!(
                    "{at}: {key_path} = {value}{label} is in the documented range \"{}\", but refused: {e}",
                    row.ty
                )),
                (Ok(_), false) => r.failures.push(format!(
                    "{at}: {key_path} = {value}{label} is outside the documented range \"{}\", but accepted",
                    row.ty
                )),
            }
        }
    }
}

/// The rows of the shape table: per shape, its parameters as rows.
fn shape_rows<'a>(t: &'a MdTable) -> Vec<(String, Row<'a>)> {
    // Per shape, its (parameter, type, default).
    type Params = Vec<(String, String, String)>;
    let mut by_shape: Vec<(String, Params)> = Vec::new();
    let mut out = Vec::new();
    for (line, c) in &t.rows {
        let shape = c[0].trim_matches('`').trim_matches('"').to_string();
        let mut params = Vec::new();
        if let Some(other) = c[1].strip_prefix("as `").and_then(|s| s.strip_suffix('`')) {
            let Some((_, p)) = by_shape.iter().find(|(s, _)| s == other) else {
                panic!("docs/scene-format.md:{line}: \"as `{other}`\" before {other}'s row");
            };
            params = p.clone();
        } else {
            // "`name` type (`default`), …"
            let mut rest = c[1].as_str();
            while let Some(open) = rest.find('`') {
                let after = &rest[open + 1..];
                let close = after.find('`').unwrap();
                let name = after[..close].to_string();
                let after = &after[close + 1..];
                let d = after.find("(`").unwrap_or_else(|| {
                    panic!("docs/scene-format.md:{line}: {name} has no (`default`)")
                });
                let ty = after[..d].trim().to_string();
                let after = &after[d + 2..];
                let e = after.find("`)").unwrap();
                params.push((name, ty, format!("`{}`", &after[..e])));
                rest = &after[e + 2..];
            }
        }
        for (name, ty, default) in &params {
            out.push((
                shape.clone(),
                Row {
                    section: &t.section,
                    line: *line,
                    key: name.clone(),
                    ty: ty.clone(),
                    default: Some(default.clone()),
                    lights: None,
                    meaning: String::new(),
                },
            ));
        }
        by_shape.push((shape, params));
    }
    out
}

#[test]
fn the_scene_format_tables_state_what_the_loader_does() {
    let text = std::fs::read_to_string(root().join("docs/scene-format.md")).unwrap();
    let mut r = Report::default();
    let mut limits: Vec<(usize, Vec<String>)> = Vec::new();
    let mut rows_seen = 0;
    for t in tables(&text) {
        let header: Vec<&str> = t.header.iter().map(String::as_str).collect();
        match header.as_slice() {
            ["key", "type", "default", "meaning"]
            | ["key", "type", "default", "lights", "meaning"]
            | ["key", "type", "meaning"] => {
                let col = |name: &str| header.iter().position(|h| *h == name);
                for (line, c) in &t.rows {
                    rows_seen += 1;
                    if c.len() != header.len() {
                        r.failures.push(format!(
                            "docs/scene-format.md:{line}: {} cells under a header of {}",
                            c.len(),
                            header.len()
                        ));
                        continue;
                    }
                    // One key a row (`key` in code).
                    let Some(key) = one_code(&c[0]) else {
                        r.failures.push(format!(
                            "docs/scene-format.md:{line}: \"{}\" is not one key; give each key its row",
                            c[0]
                        ));
                        continue;
                    };
                    let row = Row {
                        section: &t.section,
                        line: *line,
                        key,
                        ty: c[1].clone(),
                        default: col("default").map(|i| c[i].clone()),
                        lights: col("lights").map(|i| c[i].clone()),
                        meaning: c[header.len() - 1].clone(),
                    };
                    check_row(&row, None, &mut r);
                }
            }
            ["`shape`", "parameters (default)", "the shape"] => {
                for (shape, row) in shape_rows(&t) {
                    rows_seen += 1;
                    check_row(&row, Some(&shape), &mut r);
                }
            }
            // The environment kinds: paths, no defaults or ranges.
            ["key", "value", "the environment"] => {}
            // Per shading mode, what the maps do: no keys.
            ["", "constant", "gouraud", "phong"] => {}
            // Checked below against the key tables.
            ["what", "limit"] => limits = t.rows.clone(),
            _ => r.failures.push(format!(
                "docs/scene-format.md:{}: a table the test does not know (header {:?}, under \"{}\")",
                t.line, t.header, t.section
            )),
        }
    }

    // The Limits table's key rows repeat ranges of the key tables.
    let mut limit_rows = 0;
    for (line, c) in &limits {
        let Some(key) = c[0].strip_prefix('`').and_then(|s| s.split('`').next()) else {
            continue; // not a key: a limit of the file, an image, a mesh
        };
        let Some(rg) = range(&c[1]) else {
            r.failures.push(format!(
                "docs/scene-format.md:{line}: the limit of {key} is not a range the test reads"
            ));
            continue;
        };
        let same: Vec<&Range> = r
            .ranges_by_key
            .iter()
            .filter(|(k, _)| k == key)
            .map(|(_, x)| x)
            .collect();
        if same != [&rg] {
            r.failures.push(format!(
                "docs/scene-format.md:{line}: the Limits table gives {key} {rg:?}, its key table {same:?}"
            ));
        }
        limit_rows += 1;
    }

    // Every list entry must still be used: a stale one hides a change.
    for (s, k, _, _) in PROSE {
        if !r.used_prose.contains(&(s.to_string(), k.to_string())) {
            r.failures
                .push(format!("PROSE lists {s} {k}, which no row has now"));
        }
    }
    for (s, k, _, _) in SPECIAL_RANGES {
        if !r.used_special.contains(&(s.to_string(), k.to_string())) {
            r.failures.push(format!(
                "SPECIAL_RANGES lists {s} {k}, which no row has now"
            ));
        }
    }
    for (s, k, _) in KEY_CONTEXTS {
        if !r
            .used_key_contexts
            .contains(&(s.to_string(), k.to_string()))
        {
            r.failures
                .push(format!("KEY_CONTEXTS lists {s} {k}, which no row has now"));
        }
    }
    for (s, k, v, _) in PARSE_ONLY {
        if !r
            .used_parse_only
            .contains(&(s.to_string(), k.to_string(), v.to_string()))
        {
            r.failures.push(format!(
                "PARSE_ONLY lists {s} {k} = {v}, which no range end is now"
            ));
        }
    }
    for (s, _, _) in CONTEXTS {
        if !r.used_contexts.contains(*s) {
            r.failures.push(format!(
                "CONTEXTS has \"{s}\", which no key table is under now"
            ));
        }
    }
    eprintln!(
        "{rows_seen} key rows: the default of {} checked ({} values, {} required keys), \
         the range of {} ({} cases); {limit_rows} Limits rows agree; {} defaults skipped:\n  {}",
        r.default_rows,
        r.defaults,
        r.required,
        r.range_rows,
        r.ranges,
        r.skipped.len(),
        r.skipped.join("\n  ")
    );
    assert!(
        r.failures.is_empty(),
        "{} mismatches between docs/scene-format.md and the loader:\n{}",
        r.failures.len(),
        r.failures.join("\n")
    );
    assert!(
        r.defaults >= 80 && r.ranges >= 100,
        "too few checks: the tables were not read"
    );
}

/// What `gloss render --help` says of a scene key, against its docs row.
enum Claim {
    /// The help says `[default: V]`; the docs default is `V` (or `"V"`).
    Default(&'static str),
    /// The help says `(A-B)`; the docs range is A to B, ends included.
    Range(f64, f64),
    /// The help says the first text and the docs default cell the second.
    Says(&'static str, &'static str),
}

/// (option, docs section, key, claim).
const HELP: &[(&str, &str, &str, Claim)] = &[
    (
        "--supersample",
        "`[render]` — the frame",
        "supersample",
        Claim::Default("1"),
    ),
    (
        "--supersample",
        "`[render]` — the frame",
        "supersample",
        Claim::Range(1.0, 8.0),
    ),
    (
        "--exposure",
        "`[render]` — the frame",
        "exposure",
        Claim::Default("0"),
    ),
    (
        "--tone-map",
        "`[render]` — the frame",
        "tone_map",
        Claim::Default("none"),
    ),
    (
        "--samples",
        "`[render]` — the frame",
        "samples",
        Claim::Says(
            "[default: the scene's `samples`, else 4]",
            "4 in `gloss render`",
        ),
    ),
    (
        "--crease-angle",
        "`[[objects]]` — things to draw",
        "crease_angle",
        Claim::Range(0.0, 180.0),
    ),
    (
        "--crease-angle",
        "`[[objects]]` — things to draw",
        "crease_angle",
        Claim::Says(
            "[default for meshes without normals: 60]",
            "60 for `\"file\"` on a mesh without normals",
        ),
    ),
    (
        "--max-anisotropy",
        "Textures",
        "max_anisotropy",
        Claim::Range(1.0, 64.0),
    ),
];

/// One option's help text, its lines joined: from its `--flag` line to the next option.
fn option_help(help: &str, flag: &str) -> Option<String> {
    let mut out: Option<String> = None;
    for line in help.lines() {
        let t = line.trim_start();
        let is_option = t.starts_with('-') && line.len() - t.len() <= 6;
        if is_option {
            if out.is_some() {
                break;
            }
            if t.split([' ', ',', '=']).any(|w| w == flag) {
                out = Some(String::new());
            }
            continue;
        }
        if let Some(o) = &mut out {
            o.push(' ');
            o.push_str(t);
        }
    }
    out.map(|o| o.split_whitespace().collect::<Vec<_>>().join(" "))
}

#[test]
fn the_render_help_states_the_docs_defaults() {
    let o = Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args(["render", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    let text = std::fs::read_to_string(root().join("docs/scene-format.md")).unwrap();
    let tables = tables(&text);
    let mut failures = Vec::new();
    for (flag, section, key, claim) in HELP {
        let Some(h) = option_help(&help, flag) else {
            failures.push(format!("`gloss render --help` has no {flag}"));
            continue;
        };
        let row = tables
            .iter()
            .filter(|t| t.section == *section && t.header.first().is_some_and(|h| h == "key"))
            .flat_map(|t| t.rows.iter())
            .find(|(_, c)| one_code(&c[0]).as_deref() == Some(key));
        let Some((line, c)) = row else {
            failures.push(format!(
                "docs/scene-format.md has no {key} under \"{section}\""
            ));
            continue;
        };
        let (ty, default) = (&c[1], &c[2]);
        let at = format!("{flag} (\"{h}\") and docs/scene-format.md:{line} {key}");
        match claim {
            Claim::Default(v) => {
                let docs = one_code(default);
                let quoted = format!("\"{v}\"");
                if !h.contains(&format!("[default: {v}]")) {
                    failures.push(format!("{at}: the help does not say [default: {v}]"));
                } else if docs.as_deref() != Some(v) && docs.as_deref() != Some(&quoted) {
                    failures.push(format!(
                        "{at}: the help's default is {v}, the docs' {default}"
                    ));
                }
            }
            Claim::Range(a, b) => {
                let says = format!("({}-{})", write(*a, true), write(*b, true));
                let want = Range::Interval {
                    lo: Some(Bound::Incl(*a)),
                    hi: Some(Bound::Incl(*b)),
                    integer: false,
                    odd: false,
                };
                let docs = range(ty).map(|r| match r {
                    Range::Interval { lo, hi, odd, .. } => Range::Interval {
                        lo,
                        hi,
                        integer: false,
                        odd,
                    },
                    other => other,
                });
                if !h.contains(&says) {
                    failures.push(format!("{at}: the help does not say {says}"));
                } else if docs != Some(want) {
                    failures.push(format!(
                        "{at}: the help's range is {says}, the docs' \"{ty}\""
                    ));
                }
            }
            Claim::Says(help_text, docs_text) => {
                if !h.contains(help_text) || !default.contains(docs_text) {
                    failures.push(format!(
                        "{at}: expected the help to say \"{help_text}\" and the docs' default \"{docs_text}\""
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Defaults of scene keys stated in sentences, not table rows: (the words
/// of docs/scene-format.md, a context scene, the key's line at that default).
const SENTENCES: &[(&str, &str, &str)] = &[(
    "and optionally, for the image kinds, `color_space = \"srgb\" | \"linear\"` (default `\"srgb\"`",
    "[render.environment]\nsphere = \"checker.png\"\nKEY\n",
    "color_space = \"srgb\"",
)];

#[test]
fn the_defaults_stated_in_sentences_are_the_loaders() {
    let text = std::fs::read_to_string(root().join("docs/scene-format.md")).unwrap();
    let joined = text.split_whitespace().collect::<Vec<_>>().join(" ");
    for (words, context, line) in SENTENCES {
        assert!(
            joined.contains(words),
            "docs/scene-format.md no longer says {words}"
        );
        let key = line.split('=').next().unwrap().trim();
        let with = loaded(&scene(context, key, None, Some(line))).unwrap();
        let without = loaded(&scene(context, key, None, None)).unwrap();
        assert_eq!(with, without, "{line} is not what leaving {key} out gives");
    }
}
