//! The user docs (README.md and docs/*.md) against the command: every TOML
//! block is a scene the loader accepts, every option a `gloss` command line
//! of the docs uses is one the command has, and every picture the docs say
//! a `gloss` command draws is what that command draws now (within the
//! tolerance below). The pictures made by the Python examples are checked
//! the same way by python/tests/test_examples.py.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// README.md and every docs/*.md, with their text.
fn docs() -> Vec<(PathBuf, String)> {
    let mut files = vec![root().join("README.md")];
    let mut more: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    more.sort();
    files.extend(more);
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

/// A markdown file's fenced blocks (language, first line number, text) and
/// its prose with each paragraph's lines joined by spaces.
fn split(text: &str) -> (Vec<(String, usize, String)>, String) {
    let (mut blocks, mut prose) = (Vec::new(), String::new());
    let mut open: Option<(String, usize, String)> = None;
    for (n, line) in text.lines().enumerate() {
        match (&mut open, line.trim_start().strip_prefix("```")) {
            (None, Some(lang)) => open = Some((lang.trim().to_string(), n + 2, String::new())),
            (Some(_), Some(_)) => blocks.push(open.take().unwrap()),
            (Some((_, _, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) if line.trim().is_empty() => prose.push('\n'),
            (None, None) => {
                prose.push_str(line);
                prose.push(' ');
            }
        }
    }
    (blocks, prose)
}

#[test]
fn every_toml_block_of_the_docs_is_a_scene() {
    let mut checked = 0;
    for (path, text) in docs() {
        for (lang, line, body) in split(&text).0 {
            if lang != "toml" {
                continue;
            }
            // The loader checks keys, types, values and ranges without
            // opening the files a block names.
            let scene = root().join("docs").join("snippet.toml");
            if let Err(e) = gloss::scene_file::parse(&body, gloss::scene_file::Format::Toml, &scene)
            {
                panic!(
                    "{}:{line}: the TOML block is not a valid scene: {e}",
                    path.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 5, "only {checked} TOML blocks found");
}

/// Every ```toml job block of the docs (docs/batch.md) is a job file the
/// batch runner accepts.
#[test]
fn every_job_block_of_the_docs_is_a_job() {
    let mut checked = 0;
    for (path, text) in docs() {
        for (lang, line, body) in split(&text).0 {
            if lang != "toml job" {
                continue;
            }
            let job = root().join("docs/examples/batch/snippet.toml");
            if let Err(e) = gloss_batch::Job::from_toml(&body, &job) {
                panic!(
                    "{}:{line}: the block is not a valid job: {e}",
                    path.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 2, "only {checked} job blocks found");
}

/// Every `gloss SUB …` of the docs: in code blocks (a line each) and in
/// inline code, as (file, words).
fn command_lines() -> Vec<(PathBuf, Vec<String>)> {
    let mut out = Vec::new();
    for (path, text) in docs() {
        let (blocks, prose) = split(&text);
        // In a block, a line of options alone continues the command above it
        // (the README's synopsis).
        let mut lines: Vec<String> = Vec::new();
        for (_, _, body) in blocks.iter().filter(|(l, _, _)| l == "sh" || l.is_empty()) {
            for l in body.lines() {
                let code = l.split('#').next().unwrap_or("");
                match (code.trim_start().starts_with("--"), lines.last_mut()) {
                    (true, Some(last)) => {
                        last.push(' ');
                        last.push_str(code);
                    }
                    _ => lines.push(code.to_string()),
                }
            }
        }
        lines.extend(prose.split('`').skip(1).step_by(2).map(str::to_string));
        for l in lines {
            if let Some(rest) = gloss_words(&l) {
                out.push((path.clone(), rest));
            }
        }
    }
    out
}

/// The subcommands of `gloss`.
const SUBCOMMANDS: &[&str] = &[
    "render", "info", "bench", "mipmaps", "compare", "profile", "trace", "gallery", "lab", "batch",
];

/// The words after `gloss` of a line that runs a subcommand — `gloss …`,
/// `target/release/gloss …` or `cargo run … -p gloss-cli -- …` — without
/// its `# comment`.
fn gloss_words(line: &str) -> Option<Vec<String>> {
    let code = line.split('#').next().unwrap_or("");
    let words: Vec<String> = code.split_whitespace().map(str::to_string).collect();
    let at = words
        .iter()
        .position(|w| w == "gloss" || w.ends_with("/gloss"))
        .or_else(|| words.iter().position(|w| w == "--"))?
        + 1;
    let rest = words.get(at..)?;
    rest.first()
        .is_some_and(|s| SUBCOMMANDS.contains(&s.as_str()))
        .then(|| rest.to_vec())
}

#[test]
fn every_option_the_docs_give_a_command_exists() {
    let mut checked = 0;
    let mut helps = std::collections::HashMap::new();
    for (path, words) in command_lines() {
        let sub = words[0].clone();
        let help = helps.entry(sub.clone()).or_insert_with(|| {
            let o = Command::new(env!("CARGO_BIN_EXE_gloss"))
                .args([sub.as_str(), "--help"])
                .output()
                .unwrap();
            String::from_utf8_lossy(&o.stdout).into_owned()
        });
        for w in words.iter().filter(|w| w.starts_with("--")) {
            let flag = w
                .split('=')
                .next()
                .unwrap()
                .trim_end_matches([',', '.', ')']);
            assert!(
                help.contains(&format!("{flag} ")) || help.contains(&format!("{flag}\n")),
                "{}: `gloss {}` uses {flag}, which `gloss {sub} --help` does not list",
                path.display(),
                words.join(" ")
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "only {checked} options found in the docs");
}

/// The `gloss` command lines of the docs' shell blocks, as (file, words):
/// what a reader copies into a terminal.
fn block_commands() -> Vec<(PathBuf, Vec<String>)> {
    let mut out = Vec::new();
    for (path, text) in docs() {
        let (blocks, _) = split(&text);
        for (_, _, body) in blocks.iter().filter(|(l, _, _)| l == "sh" || l.is_empty()) {
            for l in body.lines() {
                if let Some(rest) = gloss_words(l) {
                    out.push((path.clone(), rest));
                }
            }
        }
    }
    out
}

/// A synopsis line (`gloss render [SCENE] -o out.png`, `--shading a|b`)
/// names placeholders, not files: it is read by the option check above,
/// not run.
fn is_synopsis(words: &[String]) -> bool {
    words.iter().any(|w| {
        w.contains(['[', '|', '…'])
            || (w.len() > 1 && w.chars().all(|c| c.is_ascii_uppercase() || c == '.'))
    })
}

/// Every `gloss` command of the docs' shell blocks runs as written (from
/// the repository's root, its output redirected into a fresh folder) and
/// exits 0: the files it names are the repository's. A synopsis line is
/// left to the option check; `gloss bench` takes minutes and `gloss lab`
/// serves until stopped: their own tests run them.
#[test]
fn every_docs_command_runs() {
    let out_dir = std::env::temp_dir().join(format!("gloss-docs-run-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let (mut ran, mut synopses) = (0, 0);
    for (path, mut words) in block_commands() {
        if is_synopsis(&words) {
            synopses += 1;
            continue;
        }
        if words[0] == "bench" {
            eprintln!(
                "not run (minutes long; tests/cli.rs runs bench): gloss {}",
                words.join(" ")
            );
            continue;
        }
        if words[0] == "lab" {
            eprintln!(
                "not run (a server that runs until stopped; tests/lab.rs starts it): gloss {}",
                words.join(" ")
            );
            continue;
        }
        let command = words.join(" ");
        for k in 1..words.len() {
            let named = &words[k];
            if matches!(words[k - 1].as_str(), "-o" | "--output") {
                let name = Path::new(named).file_name().unwrap().to_owned();
                words[k] = out_dir.join(name).to_string_lossy().into_owned();
            } else if words[k - 1] == "--vary" {
                // A scene key path and its values (docs/compare.md), not a file.
            } else if !named.starts_with('-') && named.contains(['.', '/']) {
                assert!(
                    root().join(named).exists(),
                    "{}: `gloss {command}` names {named}, which the repository does not have",
                    path.display()
                );
            }
        }
        let o = Command::new(env!("CARGO_BIN_EXE_gloss"))
            .args(&words)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: `gloss {command}` failed:\n{}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        ran += 1;
    }
    eprintln!("ran {ran} docs command(s); {synopses} synopsis line(s) left to the option check");
    assert!(ran >= 2 && synopses >= 3, "ran {ran}, synopses {synopses}");
}

/// A docs picture and its command's output may differ by this much: at most
/// 0.1 % of the pixels by more than 2 levels (of 255) in any channel. The
/// renderer is deterministic, so in practice they are equal; a change that
/// moves pixels must regenerate the picture with its command.
const MAX_DIFFERING: f64 = 0.001;
const LEVELS: u8 = 2;

/// The pictures the docs say a `gloss` command draws, with that command as
/// the docs write it (`OUT` the output file) and the docs that say so.
const PICTURES: &[(&str, &str, &str)] = &[
    (
        "teapot.png",
        "cargo run --release -p gloss-cli -- render -o teapot.png",
        "README.md",
    ),
    (
        "globe.png",
        "gloss render docs/examples/globe.toml -o globe.png",
        "docs/scene-format.md",
    ),
    (
        "reflections.png",
        "gloss render docs/examples/reflections.toml -o reflections.png",
        "docs/scene-format.md",
    ),
    (
        "shading-modes.png",
        "gloss compare --vary shading=constant,gouraud,phong --size 400x300 --shadows off -o shading-modes.png",
        "docs/compare.md",
    ),
    (
        "mach-bands.png",
        "gloss profile docs/examples/mach_bands.toml --row 150 --vary shading=constant,gouraud,phong -o mach-bands.png",
        "docs/profile.md",
    ),
];

/// docs/images/make.sh runs every command of [`PICTURES`], writing the
/// picture into docs/images, so that the script makes what the docs say
/// and this test checks.
#[test]
fn make_sh_runs_every_docs_picture_command() {
    let script = std::fs::read_to_string(root().join("docs/images/make.sh")).unwrap();
    let lines: Vec<Vec<&str>> = script
        .lines()
        .map(|l| l.split_whitespace().collect())
        .filter(|w: &Vec<&str>| w.first() == Some(&"gloss"))
        .collect();
    for &(picture, command, _) in PICTURES {
        let words = gloss_words(command).unwrap();
        let target = format!("\"$images/{picture}\"");
        let want: Vec<&str> = std::iter::once("gloss")
            .chain(words.iter().map(|w| match w.as_str() {
                w if w == picture => target.as_str(),
                w => w,
            }))
            .collect();
        assert!(
            lines.contains(&want),
            "docs/images/make.sh does not run `{}`",
            want.join(" ")
        );
    }
}

#[test]
fn every_docs_picture_of_a_command_is_what_it_draws() {
    let out = root().join("target/test-output/docs-pictures");
    std::fs::create_dir_all(&out).unwrap();
    let mut failures = Vec::new();
    for &(picture, command, doc) in PICTURES {
        // The docs say so, in these words (lines joined).
        let text = std::fs::read_to_string(root().join(doc)).unwrap();
        let joined = split(&text).1
            + &split(&text)
                .0
                .iter()
                .map(|b| b.2.clone())
                .collect::<String>();
        let joined = joined.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(joined.contains(command), "{doc} no longer says `{command}`");
        let args: Vec<&str> = command.split_whitespace().collect();
        let from = args.iter().position(|w| SUBCOMMANDS.contains(w)).unwrap();
        let made = out.join(format!("actual-{picture}"));
        let mut run: Vec<String> = args[from..].iter().map(|s| s.to_string()).collect();
        let o = run.iter().position(|w| w == "-o").unwrap();
        run[o + 1] = made.to_string_lossy().into_owned();
        let r = Command::new(env!("CARGO_BIN_EXE_gloss"))
            .args(&run)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "`{command}` failed: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let a = image::open(&made).unwrap().to_rgb8();
        let b = image::open(root().join("docs/images").join(picture))
            .unwrap()
            .to_rgb8();
        if a.dimensions() != b.dimensions() {
            failures.push(format!(
                "docs/images/{picture} is {:?}, `{command}` draws {:?}",
                b.dimensions(),
                a.dimensions()
            ));
            continue;
        }
        let mut diff = image::RgbImage::new(a.width(), a.height());
        let mut over = 0usize;
        let mut worst = 0u8;
        for ((pa, pb), pd) in a.pixels().zip(b.pixels()).zip(diff.pixels_mut()) {
            let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap();
            worst = worst.max(d);
            over += usize::from(d > LEVELS);
            *pd = image::Rgb([d.saturating_mul(8); 3]);
        }
        let share = over as f64 / (a.width() * a.height()) as f64;
        if share > MAX_DIFFERING {
            let d = out.join(format!("diff-{picture}"));
            diff.save(&d).unwrap();
            failures.push(format!(
                "docs/images/{picture} is not what `{command}` draws: {:.2} % of the pixels differ by \
                 more than {LEVELS} levels (up to {worst}); actual {}, difference (x8) {}; \
                 regenerate the picture with the command",
                share * 100.0,
                made.display(),
                d.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
