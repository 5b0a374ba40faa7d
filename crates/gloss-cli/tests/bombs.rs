//! The bomb corpus (docs/robustness.md, "Bombs"): each hostile input,
//! given to the built `gloss` (`info` and `render`), must be refused with
//! a clear error and a non-zero exit in under a second of wall time, with
//! a peak resident set under 100 MB measured from the child's own
//! resource usage (`wait4`'s `ru_maxrss`). The files are in
//! `crates/gloss/tests/data/bombs/`; the large ones (10⁶ objects, a 62 MB
//! array, deep nesting, a 200 MB OBJ) are written here into a temporary
//! folder. Linux only (`ru_maxrss` in KiB, `/dev/zero`); elsewhere the test
//! says it is skipped.

mod common;

use std::path::{Path, PathBuf};

/// The refused run of one bomb.
#[cfg(target_os = "linux")]
struct Refusal {
    code: i32,
    stderr: String,
    wall: std::time::Duration,
    max_rss_kib: i64,
}

/// Runs `gloss ARGS` in `dir` under a 2 GiB address-space guard (so that
/// a bomb that is not refused fails the test instead of filling the
/// machine), and collects its exit code, stderr, wall time and peak RSS.
#[cfg(target_os = "linux")]
fn run(dir: &Path, args: &[&str]) -> Refusal {
    use std::io::Read;
    use std::os::unix::process::{CommandExt, ExitStatusExt};
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_gloss"));
    cmd.args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe and touches only the child.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 2 << 30,
                rlim_max: 2 << 30,
            };
            libc::setrlimit(libc::RLIMIT_AS, &limit);
            Ok(())
        });
    }
    let start = std::time::Instant::now();
    let mut child = cmd.spawn().expect("the gloss binary runs");
    let mut err = child.stderr.take().expect("piped stderr");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: the pid is our own child's, not yet reaped; both pointers
    // are to live locals.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    let wall = start.elapsed();
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let code = std::process::ExitStatus::from_raw(status)
        .code()
        .unwrap_or(-1);
    Refusal {
        code,
        stderr: reader.join().unwrap_or_default(),
        wall,
        max_rss_kib: usage.ru_maxrss,
    }
}

fn bombs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../gloss/tests/data/bombs")
}

/// The bombs written by the test: (file name, contents maker).
fn write_large(dir: &Path) {
    use std::fmt::Write as _;
    // 10⁶ objects, 26 bytes each (26 MB of JSON).
    let mut s = String::from("{\"objects\":[");
    for i in 0..1_000_000 {
        if i > 0 {
            s.push(',');
        }
        s.push_str("{\"mesh\":{\"shape\":\"cube\"}}");
    }
    s.push_str("]}");
    std::fs::write(dir.join("objects-1e6.json"), s).unwrap();
    // 100 000 `[` inside the objects key.
    let deep = format!(
        "{{\"objects\":{}{}}}",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    std::fs::write(dir.join("deep.json"), deep).unwrap();
    // 62 MB of TOML, one 31-million-entry array.
    let mut t = String::with_capacity(62_000_100);
    t.push_str("[render]\nbackground = [");
    for _ in 0..31_000_000 {
        t.push_str("1,");
    }
    t.push_str("]\n");
    std::fs::write(dir.join("array-62mb.toml"), t).unwrap();
    // A 200 MB OBJ (sparse: its size is known, its bytes never read).
    let obj = std::fs::File::create(dir.join("big.obj")).unwrap();
    obj.set_len(200 << 20).unwrap();
    let mut scene = String::new();
    let _ = writeln!(scene, "[[objects]]\nmesh = \"big.obj\"");
    std::fs::write(dir.join("big-obj.toml"), scene).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn every_bomb_is_refused_quickly_in_little_memory() {
    let dir = common::temp_dir("bombs", "all");
    write_large(&dir);
    let b = bombs();
    let f = |name: &str| b.join(name).to_str().unwrap().to_string();
    let t = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let out = t("out.png");
    // (what, the scene or model, the words the error must hold, more
    // arguments). The three scene maps need 3.3 GB, within the default
    // 4 GiB (estimated 4.2 GB): they are refused under 3 GiB.
    let cases: Vec<(&str, String, &str, &[&str])> = vec![
        (
            "a device as the scene",
            "/dev/zero".into(),
            "not a regular file",
            &[],
        ),
        (
            "a device as a mesh",
            f("dev-zero-mesh.toml"),
            "not a regular file",
            &[],
        ),
        (
            "a device as a texture",
            f("dev-zero-texture.toml"),
            "not a regular file",
            &[],
        ),
        (
            "a device as an environment",
            f("dev-zero-env.toml"),
            "not a regular file",
            &[],
        ),
        (
            "6.7e8 triangles in 1 KB",
            f("triangles.toml"),
            "over the memory limit",
            &[],
        ),
        (
            "a 4096² plane",
            f("plane-4096.toml"),
            "over the memory limit",
            &[],
        ),
        (
            "a 4096² uv_sphere",
            f("sphere-4096.toml"),
            "over the memory limit",
            &[],
        ),
        ("bounces = 100", f("bounces-100.toml"), "bounces", &[]),
        (
            "three 2048² scene maps, 8 bounces",
            f("scene-maps-3x2048.toml"),
            "over the memory limit",
            &["--memory-limit", "3GiB"],
        ),
        (
            "a PNG declaring 65535²",
            f("png-65535.toml"),
            "65535x65535",
            &[],
        ),
        (
            "an 8192² 16-bit PNG",
            f("png-8192.toml"),
            "the memory limit has",
            &[],
        ),
        (
            "a glTF accessor of 2^32 elements",
            f("gltf-count.toml"),
            "4294967296 elements",
            &[],
        ),
        (
            "a glTF accessor of 2^32 zeros",
            f("gltf-count-sparse.gltf"),
            "4294967296 elements",
            &[],
        ),
        (
            "10^6 objects",
            t("objects-1e6.json"),
            "over the memory limit",
            &[],
        ),
        (
            "100 000 nested arrays",
            t("deep.json"),
            "recursion limit",
            &[],
        ),
        (
            "a 62 MB array",
            t("array-62mb.toml"),
            "over the memory limit",
            &[],
        ),
        (
            "a 200 MB OBJ",
            t("big-obj.toml"),
            "over the memory limit",
            &[],
        ),
        (
            "a 200 MB OBJ alone",
            t("big.obj"),
            "over the memory limit",
            &[],
        ),
    ];
    let mut table = String::new();
    let mut failures = Vec::new();
    for (what, input, words, extra) in &cases {
        for command in ["info", "render"] {
            let mut args = vec![command, input.as_str()];
            args.extend(extra.iter());
            if command == "render" {
                args.extend(["-o", out.as_str()]);
            }
            let r = run(&dir, &args);
            table.push_str(&format!(
                "| {what} | {command} | {:.3} s | {:.1} MB |\n",
                r.wall.as_secs_f64(),
                r.max_rss_kib as f64 * 1024.0 / 1e6
            ));
            let mut wrong = Vec::new();
            if r.code == 0 {
                wrong.push("exit 0".to_string());
            }
            if !r.stderr.contains(words) {
                wrong.push(format!("stderr lacks {words:?}"));
            }
            if r.wall.as_secs_f64() >= 1.0 {
                wrong.push(format!("{:.2} s", r.wall.as_secs_f64()));
            }
            if r.max_rss_kib >= 100 * 1000 * 1000 / 1024 {
                wrong.push(format!("{} KiB peak", r.max_rss_kib));
            }
            if !wrong.is_empty() {
                failures.push(format!(
                    "{what} (gloss {}): {}\n  stderr: {}",
                    args.join(" "),
                    wrong.join(", "),
                    r.stderr.trim()
                ));
            }
        }
    }
    // The measured table, for docs/robustness.md ("Bombs"): `cargo test
    // --release -p gloss-cli --test bombs -- --nocapture`.
    println!("{table}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(not(target_os = "linux"))]
#[test]
fn every_bomb_is_refused_quickly_in_little_memory() {
    let _ = (bombs(), write_large as fn(&Path));
    eprintln!("skipped: the bomb test measures peak RSS with Linux's wait4 (docs/robustness.md)");
}

#[test]
fn memory_limit_flag_overrides_the_scene_key() {
    let dir = common::temp_dir("bombs", "flag");
    let scene = dir.join("plane.toml");
    std::fs::write(
        &scene,
        "[render]\nmemory_limit = \"64 MiB\"\n\n[[objects]]\nmesh = { shape = \"plane\", subdivisions = 512 }\n",
    )
    .unwrap();
    let s = common::arg(&scene);
    common::assert_fails_naming(
        &common::gloss(&["info", s]),
        "over the memory limit of 64.0 MiB",
    );
    common::gloss_ok(&["info", s, "--memory-limit", "1GiB"]);
    let o = common::gloss(&["info", s, "--memory-limit", "1 GiB"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    common::assert_fails_naming(
        &common::gloss(&["info", s, "--memory-limit", "16MiB"]),
        "over the memory limit of 16.0 MiB",
    );
    common::assert_fails_naming(
        &common::gloss(&["render", s, "-o", "x.png", "--memory-limit", "12 parsecs"]),
        "unknown unit",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
