//! The job file (`job.toml`, docs/batch.md): what to render — inputs (scene
//! and model files, or globs of them) × a camera set × a sweep of scene keys
//! — at which size, samples and passes, under which output names. Parsing
//! checks every key; a mistake is an [`Error::Scene`] at the file's line and
//! column with the key's path, as the scene files' errors are.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Duration;

use gloss::{Error, PassKind, Result};
use serde::Deserialize;
use toml::Spanned;

use crate::pattern::Pattern;
use crate::views::{Distance, ViewSet};

/// The largest job file read, in bytes.
pub const MAX_JOB_FILE_BYTES: u64 = 4 << 20;

/// A job, checked: every value in range, the views and the output pattern
/// parsed. Inputs are not looked up yet ([`crate::Plan::new`] does).
#[derive(Clone, Debug)]
pub struct Job {
    /// The job file, as given (messages name it).
    pub file: PathBuf,
    /// The folder inputs are relative to: the job file's.
    pub dir: PathBuf,
    /// The input specs as written, with their spans in the file.
    pub(crate) inputs: Vec<Spanned<String>>,
    /// Frame width and height; `None` keeps each scene's (a model alone: 800×600).
    pub size: Option<(u32, u32)>,
    /// Samples per pixel; `None` keeps the scene's (else 4).
    pub samples: Option<u32>,
    /// The passes written beside each picture (docs/passes.md).
    pub passes: Vec<PassKind>,
    /// The output names.
    pub pattern: Pattern,
    /// The camera set.
    pub views: ViewSet,
    /// The vertical field of view of framed views, degrees.
    pub fov: f32,
    /// The framed model's reach: its farthest vertex at this share of the
    /// way from the frame's centre to its edge.
    pub fit: f32,
    /// Scene keys and their values, in key order: the sweep is their product.
    pub vary: Vec<(String, Vec<String>)>,
    /// Render threads per frame; `None` lets the runner choose.
    pub threads: Option<usize>,
    /// Frames rendered at once; `None` lets the runner choose.
    pub workers: Option<usize>,
    /// How long one frame's render may take: a frame past it stops and
    /// fails with an error naming the limit, and the run goes on.
    pub frame_time_limit: Option<Duration>,
    /// Inputs only from inside the job's folder, and every file an input
    /// names only from inside the input's folder (`gloss::resolve::Sandbox`,
    /// docs/robustness.md): for jobs and models from others. Set by the
    /// runner (`gloss batch --sandbox`), never by the job file.
    pub sandbox: bool,
    /// The job file's text.
    pub(crate) text: String,
}

/// The file's keys, as serde reads them.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobFile {
    inputs: Spanned<Vec<Spanned<String>>>,
    size: Option<Spanned<SizeValue>>,
    samples: Option<Spanned<u32>>,
    #[serde(default)]
    passes: Vec<Spanned<String>>,
    output: Option<Spanned<String>>,
    views: Option<Spanned<ViewsFile>>,
    fov: Option<Spanned<f32>>,
    fit: Option<Spanned<f32>>,
    #[serde(default)]
    vary: BTreeMap<String, Spanned<Vec<toml::Value>>>,
    threads: Option<Spanned<usize>>,
    workers: Option<Spanned<usize>>,
    frame_time_limit: Option<Spanned<TimeValue>>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum TimeValue {
    Seconds(f64),
    Text(String),
}

#[derive(Deserialize)]
#[serde(untagged)]
enum SizeValue {
    Text(String),
    Pair([u32; 2]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewsFile {
    turntable: Option<Spanned<TurntableFile>>,
    eyes: Option<Spanned<Vec<[f32; 3]>>>,
    target: Option<Spanned<[f32; 3]>>,
    random: Option<Spanned<RandomFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TurntableFile {
    frames: u32,
    #[serde(default = "default_elevation")]
    elevation: f32,
    #[serde(default)]
    start: f32,
    #[serde(default)]
    distance: Option<DistanceValue>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RandomFile {
    count: u32,
    seed: u64,
    #[serde(default = "default_band")]
    elevation: [f32; 2],
    #[serde(default)]
    distance: Option<DistanceValue>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum DistanceValue {
    Word(String),
    Units(f32),
}

fn default_elevation() -> f32 {
    20.0
}

fn default_band() -> [f32; 2] {
    [-90.0, 90.0]
}

/// The most views one input may have, and the most frames a job may have.
pub const MAX_VIEWS: u32 = 100_000;
/// The most frames (inputs × variants × views) of a job: its plan holds
/// about half a kilobyte a frame, so a job stays under a gigabyte.
pub const MAX_FRAMES: usize = 1_000_000;

/// The default output names: a folder per input, a file per view and pass
/// (and a folder per variant when the job has a sweep).
pub const DEFAULT_OUTPUT: &str = "{model}/{view:03}_{pass}.png";
const DEFAULT_OUTPUT_VARIED: &str = "{model}/{variant:02}/{view:03}_{pass}.png";

impl Job {
    /// Reads and checks the job file at `path`.
    pub fn load(path: &Path) -> Result<Job> {
        let meta = std::fs::metadata(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        if !meta.is_file() {
            return Err(Error::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
            });
        }
        if meta.len() > MAX_JOB_FILE_BYTES {
            return Err(Error::Limit(format!(
                "{}: a job file may be at most {MAX_JOB_FILE_BYTES} bytes",
                path.display()
            )));
        }
        let bytes = std::fs::read(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        })?;
        // Inputs are found, and recorded in the manifest, by absolute
        // paths: a re-run from another folder checks the same files.
        let absolute = std::path::absolute(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let mut job = Job::from_toml(&text, path)?;
        job.dir = absolute.parent().unwrap_or(Path::new("/")).to_path_buf();
        Ok(job)
    }

    /// Checks the job `text`, read from `path` (inputs are relative to its folder).
    pub fn from_toml(text: &str, path: &Path) -> Result<Job> {
        let at = |span: Range<usize>, message: String| located(text, path, span, message);
        let file: JobFile = toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            at(span, e.message().to_string())
        })?;
        if file.inputs.get_ref().is_empty() {
            return Err(at(
                file.inputs.span(),
                "inputs: the list is empty: name at least one scene or model file".into(),
            ));
        }
        let size = match &file.size {
            None => None,
            Some(s) => Some(size_of(s.get_ref()).map_err(|m| at(s.span(), format!("size: {m}")))?),
        };
        let samples = match &file.samples {
            None => None,
            Some(s) if [1, 2, 4, 8, 16].contains(s.get_ref()) => Some(*s.get_ref()),
            Some(s) => {
                return Err(at(
                    s.span(),
                    format!("samples: {} is not 1, 2, 4, 8 or 16", s.get_ref()),
                ))
            }
        };
        let mut passes = Vec::new();
        for p in &file.passes {
            let name = p.get_ref().trim().to_ascii_lowercase().replace('-', "_");
            let kind = PassKind::from_name(&name).ok_or_else(|| {
                let names: Vec<&str> = PassKind::ALL.iter().map(|p| p.name()).collect();
                at(
                    p.span(),
                    format!(
                        "passes: unknown pass '{}' (one of {})",
                        p.get_ref(),
                        names.join(", ")
                    ),
                )
            })?;
            if passes.contains(&kind) {
                return Err(at(p.span(), format!("passes: '{name}' is listed twice")));
            }
            passes.push(kind);
        }
        let views = match &file.views {
            None => ViewSet::Own,
            Some(v) => views_of(v.get_ref(), v.span(), &at)?,
        };
        let fov = match &file.fov {
            None => 40.0,
            Some(f) if (1.0..=170.0).contains(f.get_ref()) => *f.get_ref(),
            Some(f) => return Err(at(f.span(), "fov: degrees in 1-170".into())),
        };
        let fit = match &file.fit {
            None => 0.8,
            Some(f) if *f.get_ref() > 0.0 && *f.get_ref() <= 1.0 => *f.get_ref(),
            Some(f) => return Err(at(f.span(), "fit: a share in (0, 1]".into())),
        };
        let mut vary = Vec::new();
        for (key, values) in &file.vary {
            if let Err(m) = gloss::scene_file::edit::Edit::new(key, "0") {
                return Err(at(values.span(), format!("vary: {m}")));
            }
            if values.get_ref().is_empty() {
                return Err(at(
                    values.span(),
                    format!("vary.\"{key}\": the list of values is empty"),
                ));
            }
            let texts = values.get_ref().iter().map(value_text).collect();
            vary.push((key.clone(), texts));
        }
        let pattern_text = match &file.output {
            Some(o) => o.get_ref().clone(),
            None if vary.is_empty() => DEFAULT_OUTPUT.to_string(),
            None => DEFAULT_OUTPUT_VARIED.to_string(),
        };
        let pattern = Pattern::parse(&pattern_text).map_err(|m| {
            let span = file.output.as_ref().map_or(0..0, |o| o.span());
            at(span, format!("output: {m}"))
        })?;
        let positive = |v: &Option<Spanned<usize>>, key: &str| -> Result<Option<usize>> {
            match v {
                Some(n) if *n.get_ref() == 0 || *n.get_ref() > 1024 => Err(at(
                    n.span(),
                    format!("{key}: a count in 1-1024 (leave it out to let the runner choose)"),
                )),
                Some(n) => Ok(Some(*n.get_ref())),
                None => Ok(None),
            }
        };
        let frame_time_limit = match &file.frame_time_limit {
            None => None,
            Some(t) => {
                let parsed = match t.get_ref() {
                    TimeValue::Seconds(s) => seconds(*s).map_err(|m| format!("{s}: {m}")),
                    TimeValue::Text(s) => parse_duration(s),
                };
                Some(parsed.map_err(|m| at(t.span(), format!("frame_time_limit: {m}")))?)
            }
        };
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        Ok(Job {
            file: path.to_path_buf(),
            dir,
            inputs: file.inputs.into_inner(),
            size,
            samples,
            passes,
            pattern,
            views,
            fov,
            fit,
            vary,
            threads: positive(&file.threads, "threads")?,
            workers: positive(&file.workers, "workers")?,
            frame_time_limit,
            sandbox: false,
            text: text.to_string(),
        })
    }

    /// An error at `span` of the job file.
    pub(crate) fn error_at(&self, span: Range<usize>, message: String) -> Error {
        located(&self.text, &self.file, span, message)
    }
}

/// `message` at the line and column (1-based, in characters) where `span` starts.
fn located(text: &str, file: &Path, span: Range<usize>, message: String) -> Error {
    let start = span.start.min(text.len());
    let before = &text[..text.floor_char_boundary_compat(start)];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Error::Scene {
        file: file.to_path_buf(),
        line,
        column,
        message,
    }
}

/// `str::floor_char_boundary`, which is not stable yet.
trait FloorCharBoundary {
    fn floor_char_boundary_compat(&self, i: usize) -> usize;
}

impl FloorCharBoundary for str {
    fn floor_char_boundary_compat(&self, mut i: usize) -> usize {
        while i > 0 && !self.is_char_boundary(i) {
            i -= 1;
        }
        i
    }
}

/// A vary value as the scene-key editor reads it (a TOML value's text).
fn value_text(v: &toml::Value) -> String {
    v.to_string()
}

fn size_of(v: &SizeValue) -> std::result::Result<(u32, u32), String> {
    let (w, h) = match v {
        SizeValue::Pair([w, h]) => (*w, *h),
        SizeValue::Text(t) => {
            let (w, h) = t
                .split_once(['x', 'X'])
                .ok_or_else(|| format!("'{t}' is not WxH, e.g. \"512x512\""))?;
            let n = |s: &str| {
                s.trim()
                    .parse::<u32>()
                    .map_err(|_| format!("'{t}' is not WxH, e.g. \"512x512\""))
            };
            (n(w)?, n(h)?)
        }
    };
    let side = gloss::limit::MAX_FRAME_SIDE;
    if w == 0 || h == 0 || w > side || h > side {
        return Err(format!("{w}x{h}: each side in 1-{side}"));
    }
    if u64::from(w) * u64::from(h) > gloss::limit::MAX_FRAME_PIXELS {
        return Err(format!(
            "{w}x{h}: at most {} pixels a frame",
            gloss::limit::MAX_FRAME_PIXELS
        ));
    }
    Ok((w, h))
}

fn distance_of(d: &Option<DistanceValue>) -> std::result::Result<Distance, String> {
    match d {
        None => Ok(Distance::Fit),
        Some(DistanceValue::Word(w)) if w == "fit" => Ok(Distance::Fit),
        Some(DistanceValue::Word(w)) => Err(format!(
            "distance: '{w}' is neither \"fit\" nor a number of scene units"
        )),
        Some(DistanceValue::Units(u)) if u.is_finite() && *u > 0.0 => Ok(Distance::Units(*u)),
        Some(DistanceValue::Units(u)) => Err(format!("distance: {u} is not a positive number")),
    }
}

fn views_of(
    v: &ViewsFile,
    span: Range<usize>,
    at: &dyn Fn(Range<usize>, String) -> Error,
) -> Result<ViewSet> {
    let given = [v.turntable.is_some(), v.eyes.is_some(), v.random.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(at(
            span,
            "views: give exactly one of turntable, eyes or random".into(),
        ));
    }
    if v.target.is_some() && v.eyes.is_none() {
        let s = v.target.as_ref().map_or(span.clone(), |t| t.span());
        return Err(at(s, "views.target: goes with views.eyes only".into()));
    }
    let finite = |p: &[f32; 3]| p.iter().all(|c| c.is_finite());
    if let Some(t) = &v.turntable {
        let f = t.get_ref();
        let bad = |m: String| at(t.span(), format!("views.turntable: {m}"));
        if f.frames == 0 || f.frames > MAX_VIEWS {
            return Err(bad(format!("frames: a count in 1-{MAX_VIEWS}")));
        }
        if !(-90.0..=90.0).contains(&f.elevation) {
            return Err(bad("elevation: degrees in -90-90".into()));
        }
        if !f.start.is_finite() {
            return Err(bad("start: degrees, a finite number".into()));
        }
        return Ok(ViewSet::Turntable {
            frames: f.frames,
            elevation_deg: f.elevation,
            start_deg: f.start,
            distance: distance_of(&f.distance).map_err(bad)?,
        });
    }
    if let Some(e) = &v.eyes {
        let eyes = e.get_ref();
        if eyes.is_empty() || eyes.len() > MAX_VIEWS as usize {
            return Err(at(
                e.span(),
                format!("views.eyes: a list of 1-{MAX_VIEWS} points"),
            ));
        }
        if let Some(i) = eyes.iter().position(|p| !finite(p)) {
            return Err(at(e.span(), format!("views.eyes[{i}]: not finite")));
        }
        let target = match &v.target {
            Some(t) if !finite(t.get_ref()) => {
                return Err(at(t.span(), "views.target: not finite".into()))
            }
            Some(t) => Some(glam::Vec3::from(*t.get_ref())),
            None => None,
        };
        if let Some(t) = target {
            if let Some(i) = eyes.iter().position(|p| glam::Vec3::from(*p) == t) {
                return Err(at(
                    e.span(),
                    format!("views.eyes[{i}]: the eye is the target"),
                ));
            }
        }
        return Ok(ViewSet::Eyes {
            eyes: eyes.iter().map(|p| glam::Vec3::from(*p)).collect(),
            target,
        });
    }
    let r = v.random.as_ref().expect("one of the three is given");
    let f = r.get_ref();
    let bad = |m: String| at(r.span(), format!("views.random: {m}"));
    if f.count == 0 || f.count > MAX_VIEWS {
        return Err(bad(format!("count: a count in 1-{MAX_VIEWS}")));
    }
    let [lo, hi] = f.elevation;
    if !(-90.0..=90.0).contains(&lo) || !(-90.0..=90.0).contains(&hi) || lo > hi {
        return Err(bad(
            "elevation: [lowest, highest] degrees in -90-90, lowest first".into(),
        ));
    }
    Ok(ViewSet::Random {
        count: f.count,
        seed: f.seed,
        elevation_deg: (lo, hi),
        distance: distance_of(&f.distance).map_err(bad)?,
    })
}

/// The longest time limit, in seconds.
const WEEK: f64 = 7.0 * 86400.0;

/// A duration as `frame_time_limit` and `gloss --time-limit` take it: a
/// number of seconds, or a number with `ms`, `s`, `min` (`m`) or `h`
/// (`30`, `1.5s`, `250ms`, `2min`, `1h`); more than 0 and at most a week.
pub fn parse_duration(text: &str) -> std::result::Result<Duration, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale = match unit.trim() {
        "" | "s" | "sec" => 1.0,
        "ms" => 1e-3,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        u => {
            return Err(format!(
            "{text:?}: unknown unit {u:?} (seconds, or a number with ms, s, min or h: 30s, 2min)"
        ))
        }
    };
    let value: f64 = number
        .parse()
        .map_err(|_| format!("{text:?}: not a duration (30, 30s, 250ms, 2min, 1h)"))?;
    seconds(value * scale).map_err(|m| format!("{text:?}: {m}"))
}

/// `secs` seconds as a time limit: more than 0 and at most a week (what
/// [`parse_duration`], `frame_time_limit` and Python's `time_limit=` take).
pub fn seconds(secs: f64) -> std::result::Result<Duration, String> {
    if secs > 0.0 && secs <= WEEK {
        Ok(Duration::from_secs_f64(secs))
    } else {
        Err("must be more than 0 and at most a week".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(text: &str) -> Result<Job> {
        Job::from_toml(text, Path::new("jobs/job.toml"))
    }

    #[test]
    fn a_full_job_is_read() {
        let j = job(r#"
inputs = ["models/*.obj", "room.toml"]
size = "320x200"
samples = 4
passes = ["depth", "normal"]
output = "{model}/{variant}/{view:03}_{pass}.png"
fov = 30
vary = { "objects[0].material.shininess" = [8, 32], "render.tone_map" = ["aces"] }
[views]
turntable = { frames = 36, elevation = 20, distance = "fit" }
"#)
        .unwrap();
        assert_eq!(j.size, Some((320, 200)));
        assert_eq!(j.passes, vec![PassKind::Depth, PassKind::Normal]);
        assert_eq!(j.dir, Path::new("jobs"));
        assert_eq!(j.fov, 30.0);
        assert_eq!(
            j.vary,
            vec![
                (
                    "objects[0].material.shininess".to_string(),
                    vec!["8".to_string(), "32".to_string()]
                ),
                ("render.tone_map".to_string(), vec!["\"aces\"".to_string()]),
            ]
        );
        assert!(matches!(j.views, ViewSet::Turntable { frames: 36, .. }));
    }

    #[test]
    fn frame_time_limits_are_seconds_or_durations() {
        for (value, ms) in [
            ("30", 30_000),
            ("1.5", 1500),
            ("\"250ms\"", 250),
            ("\"2min\"", 120_000),
        ] {
            let j = job(&format!(
                "inputs = [\"a.obj\"]\nframe_time_limit = {value}\n"
            ))
            .unwrap();
            assert_eq!(
                j.frame_time_limit,
                Some(Duration::from_millis(ms)),
                "{value}"
            );
        }
        assert_eq!(
            job("inputs = [\"a.obj\"]\n").unwrap().frame_time_limit,
            None
        );
        for bad in ["", "0", "-1", "1x", "s", "1e3", "8d", "1000h"] {
            assert!(parse_duration(bad).is_err(), "{bad:?} was accepted");
        }
    }

    #[test]
    fn mistakes_name_the_line_column_and_key() {
        let cases = [
            ("inputs = [\"a.obj\"]\nsize = \"12by3\"\n", 2, "size: '12by3' is not WxH"),
            ("inputs = [\"a.obj\"]\nsamples = 3\n", 2, "samples: 3 is not 1, 2, 4, 8 or 16"),
            ("inputs = [\"a.obj\"]\npasses = [\"dpeth\"]\n", 2, "unknown pass 'dpeth'"),
            ("inputs = [\"a.obj\"]\nframes = 3\n", 2, "unknown field `frames`"),
            ("inputs = []\n", 1, "inputs: the list is empty"),
            (
                "inputs = [\"a.obj\"]\n[views]\nturntable = { frames = 0 }\n",
                3,
                "views.turntable: frames: a count in 1-100000",
            ),
            (
                "inputs = [\"a.obj\"]\n[views]\nturntable = { frames = 3 }\neyes = [[0, 0, 1]]\n",
                2,
                "exactly one of turntable, eyes or random",
            ),
            ("inputs = [\"a.obj\"]\noutput = \"{modle}.png\"\n", 2, "unknown placeholder {modle}"),
            (
                "inputs = [\"a.obj\"]\n[views]\nrandom = { count = 4, seed = 1, distance = \"far\" }\n",
                3,
                "distance: 'far' is neither",
            ),
            (
                "inputs = [\"a.obj\"]\nframe_time_limit = \"5 parsecs\"\n",
                2,
                "frame_time_limit: \"5 parsecs\": unknown unit",
            ),
            ("inputs = [\"a.obj\"]\nframe_time_limit = 0\n", 2, "frame_time_limit: 0: must be more"),
        ];
        for (text, line, says) in cases {
            let e = job(text).unwrap_err();
            let shown = e.to_string();
            assert!(shown.contains(says), "{text:?}: {shown}");
            match e {
                Error::Scene { line: l, file, .. } => {
                    assert_eq!(l, line, "{text:?}: {shown}");
                    assert_eq!(file, Path::new("jobs/job.toml"));
                }
                other => panic!("{other:?}"),
            }
        }
    }
}
