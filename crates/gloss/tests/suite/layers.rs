//! The library's modules import one way (ARCHITECTURE.md, "Layers"): from
//! the leaves (errors, limits, colour) up through geometry, mapping,
//! textures, the scene model and the stages of a frame to the renderer and
//! the loaders. This test reads every `crate::` and `super::` path of
//! `src/` (outside comments and `#[cfg(test)]` modules) and fails when a
//! module uses one above it or beside it, or when files import each other
//! in a circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first. A module may use modules of lower layers only;
/// the modules of one layer do not use each other.
const LAYERS: &[&[&str]] = &[
    &["error", "math"],
    &["limits", "color", "exec", "simd"],
    &["framebuffer", "geometry", "mapping"],
    &["texture"],
    &["model"],
    &["clip", "shade"],
    &["raster", "vertex"],
    &["texturing"],
    &["render", "io"],
    &["testing"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// A source file and its module path (`["texture", "sampler"]`).
struct File {
    path: PathBuf,
    module: Vec<String>,
    text: String,
}

fn files(src: &Path) -> Vec<File> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(src).unwrap();
                let mut module: Vec<String> = rel
                    .with_extension("")
                    .iter()
                    .map(|c| c.to_string_lossy().into_owned())
                    .collect();
                if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                    module.pop();
                }
                let text = std::fs::read_to_string(&p).unwrap();
                out.push(File {
                    path: rel.to_path_buf(),
                    module,
                    text,
                });
            }
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    out
}

/// The code without comments, string literals and `#[cfg(test)]` items.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut skip_depth: Option<i32> = None;
    let mut depth = 0i32;
    let mut pending_cfg_test = false;
    for line in text.lines() {
        let mut l = line.to_string();
        if let Some(i) = l.find("//") {
            l.truncate(i);
        }
        // Drop string literals (a path in a message is not an import).
        let mut clean = String::new();
        let mut in_str = false;
        let mut prev = ' ';
        for ch in l.chars() {
            if ch == '"' && prev != '\\' {
                in_str = !in_str;
            } else if !in_str {
                clean.push(ch);
            }
            prev = ch;
        }
        let t = clean.trim();
        if t.starts_with("#[cfg(test)]") {
            pending_cfg_test = true;
            continue;
        }
        let opens = clean.matches('{').count() as i32;
        let closes = clean.matches('}').count() as i32;
        if pending_cfg_test && skip_depth.is_none() && !t.is_empty() && !t.starts_with("#[") {
            pending_cfg_test = false;
            if opens > closes {
                skip_depth = Some(depth);
            } else {
                // A one-line item (`use …;`, `mod x;`): skip it alone.
                continue;
            }
        }
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d {
                skip_depth = None;
            }
            continue;
        }
        out.push_str(&clean);
        out.push('\n');
    }
    out
}

/// The module paths a file's code names: `crate::a::b`, `crate::{a, b::c}`,
/// `super::x` (resolved against the file's own module).
fn references(file: &File) -> Vec<Vec<String>> {
    let code = code(&file.text);
    let bytes = code.as_bytes();
    let ident = |s: &str, at: usize| -> (String, usize) {
        let rest = &s[at..];
        let n = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        (rest[..n].to_string(), at + n)
    };
    // A path starting at `at`: idents separated by `::`, stopping at a brace.
    let path_at = |mut at: usize| -> Vec<String> {
        let mut p = Vec::new();
        loop {
            let (id, end) = ident(&code, at);
            if id.is_empty() {
                break;
            }
            p.push(id);
            if code[end..].starts_with("::") {
                at = end + 2;
            } else {
                break;
            }
        }
        p
    };
    let mut out = Vec::new();
    for (start, pat) in code
        .match_indices("crate::")
        .map(|(i, _)| (i, "crate::"))
        .chain(code.match_indices("super::").map(|(i, _)| (i, "super::")))
    {
        if start > 0 && (bytes[start - 1].is_ascii_alphanumeric() || bytes[start - 1] == b'_') {
            continue;
        }
        let after = start + pat.len();
        let base: Vec<String> = if pat == "crate::" {
            Vec::new()
        } else {
            // `super` of a file module is its parent module.
            let mut m = file.module.clone();
            m.pop();
            m
        };
        if code[after..].starts_with('{') {
            // `crate::{a, b::c}`: the first ident of each item.
            let close = code[after..].find('}').map_or(code.len(), |i| after + i);
            for item in code[after + 1..close].split(',') {
                let item = item.trim();
                if item.is_empty() {
                    continue;
                }
                let at = after + 1 + code[after + 1..close].find(item).unwrap();
                let mut p = base.clone();
                p.extend(path_at(at));
                out.push(p);
            }
        } else {
            let mut p = base;
            p.extend(path_at(after));
            out.push(p);
        }
    }
    out
}

/// The longest prefix of `path` that is a file's module.
fn resolve<'a>(path: &[String], modules: &'a BTreeSet<Vec<String>>) -> Option<&'a Vec<String>> {
    (1..=path.len())
        .rev()
        .find_map(|n| modules.get(&path[..n].to_vec()))
}

#[test]
fn modules_import_one_way_and_in_no_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = files(&src);
    assert!(
        files.len() > 30,
        "only {} files read from {}",
        files.len(),
        src.display()
    );
    let (checked, problems) = problems(&files);
    assert!(
        checked > 200,
        "only {checked} paths were read: the parser lost them"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Every import that runs the wrong way, every module outside LAYERS and
/// every circle between files, with the number of paths checked.
fn problems(files: &[File]) -> (usize, Vec<String>) {
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| f.module.clone()).collect();
    let mut wrong = Vec::new();
    let mut unknown = BTreeSet::new();
    let mut edges: BTreeMap<&Vec<String>, BTreeSet<&Vec<String>>> = BTreeMap::new();
    let mut checked = 0;
    for f in files {
        let Some(top) = f.module.first() else {
            continue; // lib.rs re-exports everything.
        };
        let Some(from) = layer_of(top) else {
            unknown.insert(top.clone());
            continue;
        };
        for r in references(f) {
            let Some(target) = resolve(&r, &modules) else {
                // `crate::Framebuffer`: the root's re-export hides where
                // the item lives, and so hides the direction of the import.
                if r.len() == 1 || r.first().is_some_and(|s| !s.is_empty()) {
                    wrong.push(format!(
                        "{}: uses crate::{} through the crate root; name its module",
                        f.path.display(),
                        r.join("::")
                    ));
                }
                continue;
            };
            let to_top = &target[0];
            checked += 1;
            if to_top != top {
                match layer_of(to_top) {
                    None => {
                        unknown.insert(to_top.clone());
                    }
                    Some(to) if to >= from => wrong.push(format!(
                        "{}: uses crate::{} ({} is in layer {to}, {top} in layer {from})",
                        f.path.display(),
                        r.join("::"),
                        to_top
                    )),
                    Some(_) => {}
                }
            }
            if target != &f.module && !f.module.starts_with(target) {
                edges.entry(&f.module).or_default().insert(target);
            }
        }
    }
    for m in &unknown {
        wrong.push(format!(
            "module {m} is not in LAYERS (add it, in ARCHITECTURE.md too)"
        ));
    }

    // Circles between files: a depth-first search for a back edge.
    fn visit<'a>(
        m: &'a Vec<String>,
        edges: &BTreeMap<&'a Vec<String>, BTreeSet<&'a Vec<String>>>,
        state: &mut BTreeMap<&'a Vec<String>, u8>,
        stack: &mut Vec<&'a Vec<String>>,
        circles: &mut Vec<String>,
    ) {
        state.insert(m, 1);
        stack.push(m);
        for &n in edges.get(m).into_iter().flatten() {
            match state.get(n) {
                Some(1) => {
                    let i = stack.iter().position(|s| *s == n).unwrap();
                    let names: Vec<String> = stack[i..]
                        .iter()
                        .map(|s| s.join("::"))
                        .chain([n.join("::")])
                        .collect();
                    circles.push(names.join(" -> "));
                }
                Some(_) => {}
                None => visit(n, edges, state, stack, circles),
            }
        }
        stack.pop();
        state.insert(m, 2);
    }
    let mut state = BTreeMap::new();
    let mut circles = Vec::new();
    for m in &modules {
        if !state.contains_key(m) {
            visit(m, &edges, &mut state, &mut Vec::new(), &mut circles);
        }
    }
    wrong.extend(
        circles
            .into_iter()
            .map(|c| format!("files that import each other: {c}")),
    );
    (checked, wrong)
}

/// The checker sees what it must: an upward import and a circle in a
/// made-up file are found (so a parser that reads nothing cannot pass).
#[test]
fn the_checker_finds_an_upward_import() {
    let f = File {
        path: "geometry/x.rs".into(),
        module: vec!["geometry".into(), "x".into()],
        text: "use crate::render::Renderer;\n// use crate::io::nothing;\nuse crate::{model::Scene, error};\nfn f() { super::y::g(); let s = \"crate::io\"; }\n#[cfg(test)]\nmod tests {\n    use crate::io::x;\n}\n".into(),
    };
    let refs: Vec<String> = references(&f).iter().map(|r| r.join("::")).collect();
    assert_eq!(
        refs,
        [
            "render::Renderer",
            "model::Scene",
            "error",
            "geometry::y::g"
        ],
        "{refs:?}"
    );
}

/// The checker rejects what it must: an upward import, a sideways one
/// (render and io are one layer), a path through the crate root, and the
/// circles (two files of one module; geometry and render both ways) — and
/// accepts their mends.
#[test]
fn the_checker_rejects_wrong_directions_and_circles() {
    let file = |module: &[&str], text: &str| File {
        path: format!("{}.rs", module.join("/")).into(),
        module: module.iter().map(|m| m.to_string()).collect(),
        text: text.into(),
    };
    let bad = [
        file(&["geometry"], "use crate::render::Renderer;\n"),
        file(
            &["render"],
            "use crate::io::obj;\nuse crate::geometry::Mesh;\n",
        ),
        file(&["io"], "use crate::Framebuffer;\n"),
        file(&["texture"], ""),
        file(&["texture", "a"], "use super::b::X;\n"),
        file(&["texture", "b"], "use super::a::Y;\n"),
    ];
    let (_, p) = problems(&bad);
    let has = |s: &str| p.iter().any(|x| x.contains(s));
    assert!(has("geometry.rs: uses crate::render::Renderer"), "{p:?}");
    assert!(has("render.rs: uses crate::io::obj"), "{p:?}");
    assert!(has("through the crate root"), "{p:?}");
    assert!(has("texture::a -> texture::b -> texture::a"), "{p:?}");
    assert!(has("geometry -> render -> geometry"), "{p:?}");
    assert_eq!(p.len(), 5, "{p:?}");
    let good = [
        file(&["geometry"], "use crate::error::Error;\n"),
        file(&["render"], "use crate::geometry::Mesh;\n"),
        file(&["texture"], ""),
        file(&["texture", "a"], "use super::b::X;\n"),
        file(&["texture", "b"], "use crate::mapping::Surface;\n"),
        file(&["error"], ""),
        file(&["mapping"], ""),
    ];
    let (checked, p) = problems(&good);
    assert_eq!((checked, p), (4, Vec::<String>::new()));
}

/// The standard library's transcendental functions, which differ in the
/// last bit between platforms (glibc, WebAssembly's builtins, Apple's
/// libm): every module calls `crate::math`'s instead, so a frame has the
/// same bytes on the command line and in the browser lab (src/math.rs).
#[test]
fn only_math_calls_transcendental_functions() {
    const STD: &[&str] = &[
        "sin", "cos", "tan", "sin_cos", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
        "powf", "powi", "exp", "exp2", "exp_m1", "ln", "ln_1p", "log", "log2", "log10", "cbrt",
        "hypot",
    ];
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    for file in files(&src) {
        if file.module == ["math"] {
            continue;
        }
        for (n, line) in code(&file.text).lines().enumerate() {
            for f in STD {
                let call = format!(".{f}(");
                if line.contains(&call) {
                    found.push(format!("{}: `{}`", file.path.display(), line.trim()));
                }
            }
            let _ = n;
        }
    }
    assert!(
        found.is_empty(),
        "std's transcendental functions called outside src/math.rs (use crate::math):\n{}",
        found.join("\n")
    );
    // The check sees a call where there is one.
    assert!(code("let a = x.sin();\n").contains(".sin("));
}
