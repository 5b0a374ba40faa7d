//! Builds the browser lab into the `gloss` binary (docs/lab.md, "How the
//! lab is built"): compiles `crates/gloss-web` to WebAssembly with a second
//! cargo, runs wasm-bindgen on it (the `wasm-bindgen-cli-support` library,
//! the same version as the `wasm-bindgen` crate, so no CLI needs
//! installing), and writes `lab_files.rs`: the page's files from `web/` and
//! the generated module, embedded with `include_bytes!`, for `gloss lab` to
//! serve.
//!
//! The WebAssembly toolchain is found in this order:
//! 1. the toolchain building this crate, when it has the
//!    `wasm32-unknown-unknown` target (`rustup target add
//!    wasm32-unknown-unknown`);
//! 2. Debian's `rustc-web` with `rust-web-src` and `lld-19`
//!    (`/usr/bin/cargo`, `/usr/bin/rustc`, `wasm-ld-19`), building std for
//!    the target (`-Zbuild-std`), as on the project's machines, where
//!    rustup cannot add targets.
//!
//! With neither, or with `GLOSS_LAB=off`, the binary is built without the
//! lab: cargo prints a warning saying why, and `gloss lab` says it too and
//! how to get it. A toolchain that is there but fails to build the module
//! fails the build, with its output.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The page's files' types, by extension (also written into
/// `lab_files.rs`, for files `gloss lab --web` serves from a folder).
const TYPES: &[(&str, &str)] = &[
    ("html", "text/html; charset=utf-8"),
    ("css", "text/css; charset=utf-8"),
    ("js", "text/javascript; charset=utf-8"),
    ("mjs", "text/javascript; charset=utf-8"),
    ("wasm", "application/wasm"),
    ("json", "application/json"),
    ("toml", "text/plain; charset=utf-8"),
    ("svg", "image/svg+xml"),
    ("png", "image/png"),
    ("ico", "image/x-icon"),
    ("txt", "text/plain; charset=utf-8"),
];

/// The type of a file with extension `ext`.
fn content_type(ext: &str) -> &'static str {
    TYPES
        .iter()
        .find(|t| t.0 == ext)
        .map_or("application/octet-stream", |t| t.1)
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap());
    let root = manifest.join("../..").canonicalize().unwrap();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    for watched in [
        "web",
        "crates/gloss/src",
        "crates/gloss/Cargo.toml",
        "crates/gloss-web/src",
        "crates/gloss-web/Cargo.toml",
        "docs/examples/teapot.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    println!("cargo:rerun-if-env-changed=GLOSS_LAB");

    let mut files: Vec<(String, PathBuf)> = Vec::new();
    collect(&root.join("web"), "", &mut files);
    let missing = match std::env::var("GLOSS_LAB").as_deref() {
        Ok("off") => Some("GLOSS_LAB=off was set when it was built".to_string()),
        _ => match build_module(&root, &out) {
            Ok(pkg) => {
                collect(&pkg, "pkg/", &mut files);
                None
            }
            Err(Missing(why)) => Some(why),
        },
    };
    if let Some(why) = &missing {
        println!("cargo:warning=gloss lab: built without the browser lab: {why}");
    }
    files.sort();

    let mut code = String::from("/// The lab's files: (path, content type, bytes).\n");
    code.push_str("pub const FILES: &[(&str, &str, &[u8])] = &[\n");
    for (path, file) in &files {
        let ext = path.rsplit('.').next().unwrap_or("");
        let ty = content_type(ext);
        writeln!(
            code,
            "    ({path:?}, {ty:?}, include_bytes!({:?})),",
            file.display().to_string()
        )
        .unwrap();
    }
    code.push_str("];\n");
    code.push_str("/// Content types by extension.\n");
    writeln!(code, "pub const TYPES: &[(&str, &str)] = &{TYPES:?};").unwrap();
    code.push_str("/// Why the WebAssembly module is not among them, if it is not.\n");
    writeln!(code, "pub const MISSING: Option<&str> = {missing:?};").unwrap();
    std::fs::write(out.join("lab_files.rs"), code).unwrap();
}

/// Every file under `dir` (but `pkg/`, a module built by hand for
/// development, which the built one replaces, and notes for the page's
/// developers, `*.md`), as (URL path, file).
fn collect(dir: &Path, prefix: &str, files: &mut Vec<(String, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let path = e.path();
        if path.is_dir() {
            if prefix.is_empty() && name == "pkg" {
                continue;
            }
            collect(&path, &format!("{prefix}{name}/"), files);
        } else if !name.starts_with('.') && !name.ends_with(".md") {
            files.push((format!("{prefix}{name}"), path));
        }
    }
}

/// The toolchain is not there: the reason, in words.
struct Missing(String);

/// Builds `gloss-web` for wasm32 and runs wasm-bindgen on it; returns the
/// folder with `gloss_web.js` and `gloss_web_bg.wasm`.
fn build_module(root: &Path, out: &Path) -> Result<PathBuf, Missing> {
    let target_dir = target_dir(out).join("lab-wasm-simd");
    let mut cargo = toolchain()?;
    cargo
        .current_dir(root)
        .args(["build", "--release", "--locked", "-p", "gloss-web"])
        .args(["--target", "wasm32-unknown-unknown", "--target-dir"])
        .arg(&target_dir);
    // The outer build's settings are not the module's.
    // WebAssembly SIMD (simd128, in every browser since 2021) for the
    // four-wide shading: the same IEEE operations lane by lane, so the
    // same bytes (the browser test checks them against `gloss render`).
    cargo.env("RUSTFLAGS", "-C target-feature=+simd128");
    for var in [
        "CARGO_ENCODED_RUSTFLAGS",
        "RUSTC_WRAPPER",
        "RUSTC_WORKSPACE_WRAPPER",
        "CARGO_BUILD_TARGET",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_RUSTFLAGS",
        "CARGO_PROFILE_RELEASE_DEBUG",
    ] {
        cargo.env_remove(var);
    }
    let output = cargo
        .output()
        .map_err(|e| Missing(format!("could not run cargo for the module: {e}")))?;
    if !output.status.success() {
        panic!(
            "building the browser lab's WebAssembly module failed ({:?}):\n{}",
            cargo,
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let wasm = target_dir.join("wasm32-unknown-unknown/release/gloss_web.wasm");
    let pkg = out.join("lab-pkg");
    let _ = std::fs::remove_dir_all(&pkg);
    std::fs::create_dir_all(&pkg).unwrap();
    let mut bindgen = wasm_bindgen_cli_support::Bindgen::new();
    bindgen
        .input_path(&wasm)
        .web(true)
        .unwrap()
        .typescript(false)
        .out_name("gloss_web");
    if let Err(e) = bindgen.generate(&pkg) {
        panic!("wasm-bindgen on {}: {e:#}", wasm.display());
    }
    Ok(pkg)
}

/// The build's target folder, from `OUT_DIR` (`TARGET/PROFILE/build/NAME-HASH/out`).
fn target_dir(out: &Path) -> PathBuf {
    out.ancestors()
        .nth(4)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| out.join("target"))
}

/// A cargo that builds for `wasm32-unknown-unknown`, as the module doc says.
fn toolchain() -> Result<Command, Missing> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let sysroot = Command::new(&rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    if let Some(sysroot) = &sysroot {
        if sysroot
            .join("lib/rustlib/wasm32-unknown-unknown/lib")
            .is_dir()
        {
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let mut c = Command::new(cargo);
            c.env("RUSTC", &rustc);
            return Ok(c);
        }
    }
    let debian = Path::new("/usr/bin");
    let std_src = Path::new("/usr/lib/rustlib/src/rust/library");
    let linker = ["wasm-ld-19", "wasm-ld"]
        .into_iter()
        .find(|l| Command::new(l).arg("--version").output().is_ok());
    match (
        debian.join("cargo").is_file() && debian.join("rustc").is_file(),
        std_src.is_dir(),
        linker,
    ) {
        (true, true, Some(linker)) => {
            let mut c = Command::new(debian.join("cargo"));
            c.env("RUSTC", debian.join("rustc"))
                .env("RUSTC_BOOTSTRAP", "1")
                .env("CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER", linker)
                .args(["-Zbuild-std=std,panic_abort"]);
            Ok(c)
        }
        _ => Err(Missing(
            "no Rust toolchain for wasm32-unknown-unknown: add the target \
             (rustup target add wasm32-unknown-unknown) or, on Debian, \
             apt-get install rustc-web cargo-web rust-web-src lld-19; then rebuild"
                .to_string(),
        )),
    }
}
