//! `gloss batch` (docs/batch.md): frames equal to `gloss render`'s, a
//! killed run resumed to the same bytes, a broken input failing alone, the
//! manifest verified, and the job file's mistakes named at their lines.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{arg, assert_fails_naming, gloss, gloss_ok, stderr, stdout, temp_dir};

/// A tetrahedron, as an OBJ file.
const TETRA: &str = "v 0 1 0\nv -1 -0.6 0.7\nv 1 -0.6 0.7\nv 0 -0.6 -1\n\
                     f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";

/// A scene file with a sphere whose colour the sweep varies.
const BALL: &str = r#"
[[lights]]
type = "ambient"
intensity = 0.3

[[lights]]
type = "directional"
direction = [0.5, -1, -0.7]

[[objects]]
name = "ball"
mesh = { shape = "icosphere" }
material = { kd = [0.8, 0.3, 0.2] }
shading = "phong"
"#;

/// A folder with `models/tetra.obj`, `models/cube.obj` (a cube shape's
/// scene file stands in as a second kind) and `ball.toml`.
fn inputs(dir: &Path) {
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(dir.join("models/tetra.obj"), TETRA).unwrap();
    std::fs::write(dir.join("ball.toml"), BALL).unwrap();
}

fn write_job(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("job.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file under `dir` (relative path → bytes), the manifest left out.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "manifest.jsonl" {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

fn manifest(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("manifest.jsonl"))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

#[test]
fn batch_frames_are_gloss_render_pictures() {
    let dir = temp_dir("batch", "same");
    inputs(&dir);
    let job = write_job(
        &dir,
        r#"
inputs = ["models/*.obj", "ball.toml"]
size = "64x48"
samples = 4
passes = ["depth"]
fov = 35
fit = 0.7
[views]
turntable = { frames = 3, elevation = 25, start = 10 }
"#,
    );
    let out = dir.join("out");
    let said = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(said.contains("6 frame(s): 6 rendered"), "{said}");
    for (input, name) in [("models/tetra.obj", "tetra"), ("ball.toml", "ball")] {
        for (k, az) in [(0, 10), (1, 130), (2, 250)] {
            let picture = dir.join(format!("{name}-{k}.png"));
            gloss_ok(&[
                "render",
                arg(&dir.join(input)),
                "--size",
                "64x48",
                "--samples",
                "4",
                "--orbit",
                &format!("{az},25"),
                "--fit",
                "0.7",
                "--fov",
                "35",
                "-o",
                arg(&picture),
            ]);
            let batch = out.join(format!("{name}/{k:03}_color.png"));
            assert_eq!(
                std::fs::read(&batch).unwrap(),
                std::fs::read(&picture).unwrap(),
                "{} differs from gloss render's",
                batch.display()
            );
            assert!(out.join(format!("{name}/{k:03}_depth.png")).is_file());
        }
    }
    let records = manifest(&out);
    assert_eq!(records.len(), 6);
    for r in &records {
        assert_eq!(r["status"], "ok", "{r}");
        assert_eq!(r["outputs"].as_array().unwrap().len(), 2);
        let hash = r["outputs"][0]["sha256"].as_str().unwrap();
        assert_eq!(hash.len(), 64);
    }
    // A second run finds everything done.
    let again = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(
        again.contains("0 rendered") && again.contains("6 already done"),
        "{again}"
    );
    let verified = gloss_ok(&["batch", arg(&job), "-o", arg(&out), "--verify"]);
    assert!(
        verified.contains("12 file(s) verified, 0 missing or changed"),
        "{verified}"
    );
}

#[test]
fn a_sweep_renders_each_value_as_its_scene_file_would() {
    let dir = temp_dir("batch", "sweep");
    inputs(&dir);
    let job = write_job(
        &dir,
        r#"
inputs = ["ball.toml"]
size = [40, 30]
samples = 1
vary = { "objects.ball.material.kd" = [[0.1, 0.9, 0.1], [0.9, 0.9, 0.1]] }
"#,
    );
    let out = dir.join("out");
    gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    for (s, kd) in [(0, "[0.1, 0.9, 0.1]"), (1, "[0.9, 0.9, 0.1]")] {
        let scene = dir.join(format!("ball{s}.toml"));
        std::fs::write(
            &scene,
            BALL.replace("kd = [0.8, 0.3, 0.2]", &format!("kd = {kd}")),
        )
        .unwrap();
        let picture = dir.join(format!("ball{s}.png"));
        gloss_ok(&[
            "render",
            arg(&scene),
            "--size",
            "40x30",
            "--samples",
            "1",
            "-o",
            arg(&picture),
        ]);
        let batch = out.join(format!("ball/{s:02}/000_color.png"));
        assert_eq!(
            std::fs::read(&batch).unwrap(),
            std::fs::read(&picture).unwrap()
        );
    }
    // A value the scene schema refuses names the key and the job's sweep.
    let bad = write_job(
        &dir,
        "inputs = [\"ball.toml\"]\nvary = { \"objects.ball.material.kd\" = [\"blue\"] }\n",
    );
    let o = gloss(&["batch", arg(&bad), "-o", arg(&dir.join("bad"))]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("objects.ball.material.kd"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_broken_input_fails_alone_and_is_told() {
    let dir = temp_dir("batch", "broken");
    inputs(&dir);
    std::fs::write(dir.join("models/broken.obj"), "v 0 0 0\nf 1 2 9\n").unwrap();
    let job = write_job(
        &dir,
        "inputs = [\"models/*.obj\"]\nsize = \"32x32\"\nsamples = 1\n[views]\neyes = [[0, 0, 4], [4, 0, 0]]\n",
    );
    let out = dir.join("out");
    let o = gloss(&["batch", arg(&job), "-o", arg(&out)]);
    assert_fails_naming(&o, "2 of 4 frame(s) failed");
    assert!(stderr(&o).contains("broken.obj:2:"), "{}", stderr(&o));
    assert!(stdout(&o).contains("2 rendered"), "{}", stdout(&o));
    assert!(out.join("tetra/000_color.png").is_file());
    assert!(out.join("tetra/001_color.png").is_file());
    assert!(!out.join("broken").exists());
    let errors: Vec<_> = manifest(&out)
        .into_iter()
        .filter(|r| r["status"] == "error")
        .collect();
    assert_eq!(errors.len(), 2);
    assert!(errors[0]["error"]
        .as_str()
        .unwrap()
        .contains("vertex index"));
    // Mended, a re-run renders the two frames that failed and nothing else.
    std::fs::write(dir.join("models/broken.obj"), TETRA).unwrap();
    let said = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(
        said.contains("2 rendered") && said.contains("2 already done"),
        "{said}"
    );
}

#[test]
fn verify_finds_changed_and_missing_files_and_a_rerun_mends_them() {
    let dir = temp_dir("batch", "verify");
    inputs(&dir);
    let job = write_job(
        &dir,
        "inputs = [\"models/tetra.obj\"]\nsize = \"32x24\"\nsamples = 1\n[views]\nrandom = { count = 4, seed = 9 }\n",
    );
    let out = dir.join("out");
    gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    let whole = files(&out);
    std::fs::write(out.join("tetra/001_color.png"), b"not a png").unwrap();
    std::fs::remove_file(out.join("tetra/003_color.png")).unwrap();
    let o = gloss(&["batch", arg(&job), "-o", arg(&out), "--verify"]);
    assert_fails_naming(&o, "does not match its manifest");
    assert!(
        stderr(&o).contains("001_color.png: changed"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("003_color.png"), "{}", stderr(&o));
    let said = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(said.contains("2 rendered"), "{said}");
    assert_eq!(files(&out), whole);
    // An input that changed is rendered again.
    std::fs::write(
        dir.join("models/tetra.obj"),
        TETRA.replace("v 0 1 0", "v 0 1.2 0"),
    )
    .unwrap();
    let said = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(said.contains("4 rendered"), "{said}");
}

#[test]
fn a_killed_run_resumes_to_the_bytes_of_an_uninterrupted_one() {
    let dir = temp_dir("batch", "kill");
    inputs(&dir);
    // Frames slow enough (16 samples, 256x256) that the run is still going
    // when half of the manifest is written.
    let job = write_job(
        &dir,
        "inputs = [\"ball.toml\", \"models/tetra.obj\"]\nsize = \"256x256\"\nsamples = 16\n\
         passes = [\"normal\"]\n[views]\nturntable = { frames = 24 }\n",
    );
    let whole = dir.join("whole");
    gloss_ok(&["batch", arg(&job), "-o", arg(&whole), "--workers", "2"]);
    let total = 48;
    assert_eq!(manifest(&whole).len(), total);

    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args(["batch", arg(&job), "-o", arg(&out), "--workers", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while manifest(&out).len() < total / 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let done = manifest(&out).len();
    assert!(
        done < total,
        "the run finished before it was killed: make its frames slower"
    );
    // Every file under its real name is whole: the uninterrupted run's bytes.
    let reference = files(&whole);
    for (path, bytes) in files(&out) {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.contains(".gloss-partial-") {
            continue;
        }
        assert_eq!(
            Some(&bytes),
            reference.get(&path),
            "{} is not whole",
            path.display()
        );
    }
    let said = gloss_ok(&["batch", arg(&job), "-o", arg(&out)]);
    assert!(
        said.contains(&format!("{} rendered", total - done)),
        "expected {} rendered after {done} done: {said}",
        total - done
    );
    assert_eq!(
        files(&out),
        reference,
        "no partial file is left, every file the same"
    );
}

#[test]
fn job_mistakes_name_the_file_line_and_key() {
    let dir = temp_dir("batch", "mistakes");
    inputs(&dir);
    let out = dir.join("out");
    // Three keys of 101 values: over a million variants, refused before
    // any is made.
    let values: Vec<String> = (0..101).map(|v| v.to_string()).collect();
    let list = values.join(", ");
    let million = format!(
        "inputs = [\"ball.toml\"]\n[vary]\n\"render.a\" = [{list}]\n\"render.b\" = [{list}]\n\"render.c\" = [{list}]\n"
    );
    for (text, says) in [
        ("inputs = [\"models/*.stl\"]\n", "job.toml:1:"),
        ("inputs = [\"models/*.stl\"]\n", "matches no scene or model file"),
        ("inputs = [\"nothere.obj\"]\n", "no such file"),
        ("inputs = [\"ball.toml\"]\nsamples = 5\n", "job.toml:2:11: samples: 5 is not 1, 2, 4, 8 or 16"),
        ("inputs = [\"ball.toml\"]\nsize = \"0x3\"\n", "size: 0x3: each side"),
        ("inputs = [\"ball.toml\"]\nouput = \"x.png\"\n", "unknown field `ouput`"),
        (
            "inputs = [\"ball.toml\"]\noutput = \"{model}.png\"\n[views]\nturntable = { frames = 2 }\n",
            "names the same file 'ball.png'",
        ),
        ("inputs = [\"ball.toml\"]\npasses = [\"depth\"]\noutput = \"{model}_{view}.png\"\n", "has no {pass}"),
        (million.as_str(), "1 inputs x 1030301 variants x 1 views is over 1000000 frames"),
    ] {
        let job = write_job(&dir, text);
        let o = gloss(&["batch", arg(&job), "-o", arg(&out)]);
        assert_fails_naming(&o, says);
    }
    assert!(!out.exists(), "nothing is written for a job with a mistake");
}

#[test]
fn the_sandbox_keeps_inputs_and_their_files_inside() {
    let dir = temp_dir("batch", "sandbox");
    let jobs = dir.join("jobs");
    inputs(&jobs);
    let outside = dir.join("outside.obj");
    std::fs::write(&outside, TETRA).unwrap();
    // A scene inside the job's folder whose mesh is a file outside it.
    let evil = format!("[[objects]]\nmesh = \"{}\"\n", outside.display());
    std::fs::write(jobs.join("evil.toml"), evil).unwrap();
    let job = write_job(
        &jobs,
        "inputs = [\"evil.toml\", \"models/tetra.obj\"]\nsize = \"32x24\"\nsamples = 1\n",
    );
    let o = gloss(&["batch", arg(&job), "-o", arg(&dir.join("s")), "--sandbox"]);
    assert_fails_naming(&o, "1 of 2 frame(s) failed");
    let e = stderr(&o);
    assert!(
        e.contains("evil.toml:2:") && e.contains("objects[0].mesh"),
        "{e}"
    );
    assert!(e.contains("absolute path"), "{e}");
    assert!(dir.join("s/tetra/000_color.png").is_file());
    // An OBJ whose MTL library is outside: an error at its line, not the
    // warning a missing MTL is.
    std::fs::write(dir.join("outside.mtl"), "newmtl m\nKd 1 0 0\n").unwrap();
    std::fs::write(
        jobs.join("models/escape.obj"),
        format!("mtllib {}\n{TETRA}", dir.join("outside.mtl").display()),
    )
    .unwrap();
    let escape = write_job(
        &jobs,
        "inputs = [\"models/escape.obj\"]\nsize = \"32x24\"\n",
    );
    let o = gloss(&[
        "batch",
        arg(&escape),
        "-o",
        arg(&dir.join("e")),
        "--sandbox",
    ]);
    assert_fails_naming(&o, "escape.obj:1");
    let job = write_job(
        &jobs,
        "inputs = [\"evil.toml\", \"models/tetra.obj\"]\nsize = \"32x24\"\nsamples = 1\n",
    );
    // The command on one's own files reads any path, as gloss render does.
    gloss_ok(&["batch", arg(&job), "-o", arg(&dir.join("own"))]);
    assert!(dir.join("own/evil/000_color.png").is_file());
    // Inputs from outside the job's folder: by name, or by a link.
    let up = write_job(&jobs, "inputs = [\"../outside.obj\"]\n");
    let o = gloss(&["batch", arg(&up), "-o", arg(&dir.join("u")), "--sandbox"]);
    assert_fails_naming(&o, "job.toml:1:");
    assert!(
        stderr(&o).contains("inside the job's folder only"),
        "{}",
        stderr(&o)
    );
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&outside, jobs.join("models/link.obj")).unwrap();
        let linked = write_job(&jobs, "inputs = [\"models/*.obj\"]\n");
        let o = gloss(&[
            "batch",
            arg(&linked),
            "-o",
            arg(&dir.join("l")),
            "--sandbox",
        ]);
        assert_fails_naming(&o, "leads out of the job's folder");
    }
}

/// A job of frames too slow to finish in a fraction of a second (1024² at
/// 16 samples, eight views), for the gentle stops.
fn slow_job(dir: &Path) -> PathBuf {
    inputs(dir);
    write_job(
        dir,
        "inputs = [\"ball.toml\"]\nsize = \"1024x1024\"\nsamples = 16\n\
         [views]\nturntable = { frames = 8 }\n",
    )
}

/// What a gently stopped run leaves: whole records only, no partial file,
/// and fewer frames than the job's.
fn assert_stopped_cleanly(out: &Path) -> usize {
    let records = manifest(out);
    assert!(records.len() < 8, "every frame was done: make them slower");
    assert!(records.iter().all(|r| r["status"] == "ok"), "{records:?}");
    for e in std::fs::read_dir(out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".gloss-partial-"), "{name} was left behind");
    }
    records.len()
}

#[test]
fn a_time_limit_stops_the_job_gently_and_a_rerun_resumes_it() {
    let dir = temp_dir("batch", "time-limit");
    let job = slow_job(&dir);
    let out = dir.join("out");
    let start = Instant::now();
    let o = gloss(&["batch", arg(&job), "-o", arg(&out), "--time-limit", "500ms"]);
    let took = start.elapsed();
    assert_fails_naming(
        &o,
        "the time limit of 500 ms (--time-limit) ran out while rendering",
    );
    assert!(
        stderr(&o).contains("left undone; the same command resumes"),
        "{}",
        stderr(&o)
    );
    // Stopped at the frames' next tiles, well before the watchdog's grace ends.
    assert!(took < Duration::from_millis(2400), "took {took:?}");
    let done = assert_stopped_cleanly(&out);
    let plan = gloss_ok(&["batch", arg(&job), "-o", arg(&out), "--dry-run"]);
    assert!(
        plan.contains(&format!("{} of 8 frame(s) to render", 8 - done)),
        "{plan}"
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_job_gently_with_exit_code_130() {
    let dir = temp_dir("batch", "interrupt");
    let job = slow_job(&dir);
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args(["batch", arg(&job), "-o", arg(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once the job has begun (its lock file is made before any frame).
    let start = Instant::now();
    while !out.join(".gloss-batch.lock").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the job never began"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: sending a signal to the child this test started.
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) },
        0
    );
    let o = child.wait_with_output().unwrap();
    let said = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{said}");
    assert!(said.contains("error: interrupted"), "{said}");
    assert!(
        said.contains("left undone; the same command resumes"),
        "{said}"
    );
    assert_stopped_cleanly(&out);
}

#[test]
fn a_frame_past_its_frame_time_limit_fails_alone_and_the_run_goes_on() {
    let dir = temp_dir("batch", "frame-time-limit");
    inputs(&dir);
    // The ball at 4096² and 16 samples: seconds a frame. The tetrahedron
    // alone at 800×600: a few dozen milliseconds.
    let heavy = format!("[render]\nwidth = 4096\nheight = 4096\nsamples = 16\n{BALL}");
    std::fs::write(dir.join("heavy.toml"), heavy).unwrap();
    let job = write_job(
        &dir,
        "inputs = [\"heavy.toml\", \"models/tetra.obj\"]\nframe_time_limit = \"500ms\"\n\
         output = \"{model}/{view}.png\"\n[views]\nturntable = { frames = 2 }\n",
    );
    let out = dir.join("out");
    let o = gloss(&["batch", arg(&job), "-o", arg(&out)]);
    assert_fails_naming(&o, "2 of 4 frame(s) failed");
    let records = manifest(&out);
    assert_eq!(records.len(), 4, "{records:?}");
    for r in &records {
        let key = r["key"].as_str().unwrap();
        if key.starts_with("heavy") {
            assert_eq!(r["status"], "error", "{r}");
            let e = r["error"].as_str().unwrap();
            assert!(e.contains("time limit of 0.5 s (frame_time_limit)"), "{e}");
        } else {
            assert_eq!(r["status"], "ok", "{r}");
        }
    }
    assert!(
        stderr(&o).contains("failed: heavy.toml|0|0: the frame's time limit"),
        "{}",
        stderr(&o)
    );
}
