//! The fuzz targets' checks on the stable toolchain (docs/robustness.md,
//! "Fuzzing"): every input the fuzzer found that crashed, hung or ran out
//! of memory (`tests/data/fuzz/<target>/`, each kept as a regression) and
//! the committed, minimised corpus (`fuzz/corpus/<target>/`) go through
//! the very checks the targets run, compiled from the fuzz crate's own
//! source. CI has no cargo-fuzz; this is how it checks them.

#[allow(dead_code)]
#[path = "../../../../fuzz/src/lib.rs"]
mod checks;

use std::path::{Path, PathBuf};

fn inputs(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
                .collect()
        })
        .unwrap_or_default();
    out.sort();
    out
}

/// Runs `target`'s check on every file in `dir`; the files whose check
/// panicked, with the panic's message.
fn replay(target: &str, dir: &Path) -> (usize, Vec<String>) {
    let check = checks::TARGETS
        .iter()
        .find(|(name, _)| *name == target)
        .unwrap_or_else(|| panic!("no target {target}"))
        .1;
    let files = inputs(dir);
    let mut failed = Vec::new();
    for f in &files {
        let data = std::fs::read(f).unwrap();
        if let Err(e) = std::panic::catch_unwind(|| check(&data)) {
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            failed.push(format!("{}: {message}", f.display()));
        }
    }
    (files.len(), failed)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

macro_rules! target {
    ($name:ident) => {
        mod $name {
            use super::*;

            /// Every regression input of this target passes its check.
            #[test]
            fn regressions() {
                let dir = root().join("tests/data/fuzz").join(stringify!($name));
                let (_, failed) = replay(stringify!($name), &dir);
                assert!(failed.is_empty(), "{}", failed.join("\n"));
            }

            /// The committed corpus passes the target's check, input by input.
            #[test]
            fn corpus() {
                let dir = root().join("../../fuzz/corpus").join(stringify!($name));
                let (n, failed) = replay(stringify!($name), &dir);
                assert!(n > 0, "no corpus in {}", dir.display());
                assert!(failed.is_empty(), "{}", failed.join("\n"));
            }
        }
    };
}

target!(scene_toml);
target!(scene_json);
target!(obj);
target!(mtl);
target!(gltf);
target!(glb);
target!(image);
target!(environment);
target!(render);

/// Every target of the fuzz crate is replayed here.
#[test]
fn every_target_is_replayed() {
    let names: Vec<&str> = checks::TARGETS.iter().map(|(n, _)| *n).collect();
    let bins = std::fs::read_to_string(root().join("../../fuzz/Cargo.toml")).unwrap();
    for n in &names {
        assert!(
            bins.contains(&format!("name = \"{n}\"")),
            "{n} is not a fuzz target"
        );
    }
    let replayed = [
        "scene_toml",
        "scene_json",
        "obj",
        "mtl",
        "gltf",
        "glb",
        "image",
        "environment",
        "render",
    ];
    assert_eq!(names, replayed);
}
