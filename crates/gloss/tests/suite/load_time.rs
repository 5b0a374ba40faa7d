//! A scene's load time is linear in its number of objects (issue 18 §2,
//! docs/robustness.md "Load time"): ten times the objects may take at most
//! a bounded multiple (30×, for the 10× of linear growth, so a noisy
//! machine cannot make it flake) of the time, where a quadratic loader
//! takes 100×. Timed is `scene_file::from_str`, parsing and building, of
//! generated JSON and TOML scenes whose objects are cubes, one in eight of
//! its own size (so that the build's mesh sharing is timed with many
//! distinct meshes too).
//!
//! The counts: 10⁴ and 10⁵ JSON objects in an optimised build without
//! debug assertions (`cargo test --release`), 2·10³ and 2·10⁴ with them
//! (`cargo test`), which still tells quadratic growth from linear but keeps
//! the suite quick; 10³ and 10⁴ TOML objects in both (below 10³ a load is a
//! few milliseconds, too short to time: 500 → 5000 measured 23×, 10³ → 10⁴
//! 16×, on the machine of docs/robustness.md).

use std::path::Path;
use std::time::{Duration, Instant};

use gloss::scene_file::{self, Format};

/// The largest ratio of times allowed for ten times the objects.
const MAX_RATIO: f64 = 30.0;

/// Runs of the smaller scene in one attempt (the least time counts).
const RUNS: usize = 3;

/// Attempts (the smaller scene's runs, then the larger scene once) before
/// the test fails: the suite's other tests share the cores, and a larger
/// load is likelier to be interrupted; a quadratic loader fails them all
/// (and one attempt more than three times over the bound ends the test).
const ATTEMPTS: usize = 5;

fn scene(n: usize, format: Format) -> String {
    let mut s = String::with_capacity(n * 120);
    let side = (n as f64).sqrt() as usize + 1;
    // One object in eight has a cube of its own size.
    let size = |i: usize| {
        if i % 8 == 0 {
            0.5 + i as f64 * 1e-6
        } else {
            0.5
        }
    };
    match format {
        Format::Json => {
            s.push_str(
                "{\"render\": {\"width\": 64, \"height\": 48},\n\
                 \"lights\": [{\"type\": \"directional\", \"direction\": [0, -1, -1]}],\n\
                 \"objects\": [\n",
            );
            for i in 0..n {
                let sep = if i + 1 == n { "" } else { "," };
                s.push_str(&format!(
                    " {{\"mesh\": {{\"shape\": \"cube\", \"size\": {}}}, \
                     \"transform\": {{\"translate\": [{}, 0, {}]}}, \
                     \"material\": {{\"kd\": [0.8, 0.3, 0.2]}}}}{sep}\n",
                    size(i),
                    (i % side) as f64,
                    -((i / side) as f64)
                ));
            }
            s.push_str("]}\n");
        }
        Format::Toml => {
            s.push_str(
                "[render]\nwidth = 64\nheight = 48\n\n\
                 [[lights]]\ntype = \"directional\"\ndirection = [0, -1, -1]\n\n",
            );
            for i in 0..n {
                s.push_str(&format!(
                    "[[objects]]\nmesh = {{ shape = \"cube\", size = {} }}\n\
                     transform = {{ translate = [{}, 0, {}] }}\n\
                     material = {{ kd = [0.8, 0.3, 0.2] }}\n\n",
                    size(i),
                    (i % side) as f64,
                    -((i / side) as f64)
                ));
            }
        }
    }
    s
}

fn load_time(text: &str, format: Format, n: usize) -> Duration {
    let file = match format {
        Format::Json => Path::new("cubes.json"),
        Format::Toml => Path::new("cubes.toml"),
    };
    let t = Instant::now();
    let loaded = scene_file::from_str(text, format, file).unwrap_or_else(|e| panic!("{e}"));
    let elapsed = t.elapsed();
    assert_eq!(loaded.scene.objects.len(), n);
    drop(loaded);
    elapsed
}

/// `scene` on one line, as a program's JSON often is: a column is then
/// counted in a line as long as the file.
fn one_line(text: String) -> String {
    text.replace('\n', " ")
}

fn check_linear(format: Format, small: usize, shape: fn(String) -> String) {
    let large = 10 * small;
    let (small_text, large_text) = (shape(scene(small, format)), shape(scene(large, format)));
    let mut tried = Vec::new();
    for _ in 0..ATTEMPTS {
        let t_small = (0..RUNS)
            .map(|_| load_time(&small_text, format, small))
            .min()
            .unwrap();
        let t_large = load_time(&large_text, format, large);
        let ratio = t_large.as_secs_f64() / t_small.as_secs_f64().max(1e-9);
        eprintln!(
            "{format:?}: {small} objects {t_small:?}, {large} objects {t_large:?}: {ratio:.1}x"
        );
        if ratio <= MAX_RATIO {
            return;
        }
        tried.push(format!("{t_small:?} → {t_large:?} ({ratio:.1}x)"));
        // Far over the bound is no interruption: no need to wait again.
        if ratio > 3.0 * MAX_RATIO {
            break;
        }
    }
    panic!(
        "{format:?}: {small} → {large} objects took {}: over {MAX_RATIO}x every time, loading \
         grows faster than linearly",
        tried.join(", ")
    );
}

/// 10⁴ objects (2·10³ with debug assertions), then ten times as many.
const JSON_SMALL: usize = if cfg!(debug_assertions) {
    2_000
} else {
    10_000
};
/// 10³ objects, then ten times as many.
const TOML_SMALL: usize = 1_000;

#[test]
fn json_load_time_is_linear_in_the_objects() {
    check_linear(Format::Json, JSON_SMALL, |t| t);
}

#[test]
fn json_on_one_line_load_time_is_linear_in_the_objects() {
    check_linear(Format::Json, JSON_SMALL, one_line);
}

#[test]
fn toml_load_time_is_linear_in_the_objects() {
    check_linear(Format::Toml, TOML_SMALL, |t| t);
}
