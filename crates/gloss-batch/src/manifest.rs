//! The output folder (docs/batch.md, "Resuming"): every file written under
//! a temporary name in its own folder and renamed when whole, so a killed
//! run leaves no half file under a real name; `manifest.jsonl`, one JSON
//! record appended per finished (or failed) frame after its files are in
//! place; and the rule a re-run follows: a frame is done when its latest
//! record is `ok`, has the frame's settings hash, every input file it read
//! still has its hash and every output file exists with its hash.

use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use gloss::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::plan::{Frame, Plan, Settings};
use crate::render::{sha256, CameraRecord, InputFile, Rendered};

/// The manifest's file name in the output folder.
pub const MANIFEST: &str = "manifest.jsonl";

/// What marks a file being written (`.NAME.gloss-partial-PID-N`).
const PARTIAL: &str = ".gloss-partial-";

/// The lock file a run holds in its output folder.
pub const LOCK: &str = ".gloss-batch.lock";

/// A frame's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Rendered; its files are in place.
    Ok,
    /// Failed: `error` says why; no file of it was written.
    Error,
}

/// One written output file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputFile {
    /// `color` or the pass's name.
    pub pass: String,
    /// Its path from the output folder.
    pub path: PathBuf,
    /// Its SHA-256, hex.
    pub sha256: String,
    /// Its length.
    pub bytes: u64,
}

/// A manifest line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The frame's key (`input|variant|view`).
    pub key: String,
    /// Done or failed.
    pub status: Status,
    /// What decided its pixels.
    pub settings: Settings,
    /// Their hash.
    pub settings_hash: String,
    /// The hash of the settings and of every input file: the scene's.
    #[serde(default)]
    pub scene_hash: String,
    /// The files its input read.
    #[serde(default)]
    pub inputs: Vec<InputFile>,
    /// Its files.
    #[serde(default)]
    pub outputs: Vec<OutputFile>,
    /// Its camera.
    #[serde(default)]
    pub camera: Option<CameraRecord>,
    /// Milliseconds to render and encode it (not to load its input).
    #[serde(default)]
    pub render_ms: f64,
    /// Who rendered it (`local:PID:N`, a Ray node and process).
    pub worker: String,
    /// The warnings of its load and render.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// An output folder open for writing.
pub struct Output {
    dir: PathBuf,
    manifest: Mutex<File>,
    serial: AtomicU64,
    /// Held (an exclusive lock, which the system lets go when the process
    /// ends, killed or not) while the folder is open.
    _lock: File,
}

impl Output {
    /// Opens (making it if needed) the output folder `dir`: locks it (a
    /// second run into the same folder is refused while this one lives),
    /// removes the partial files a killed run left, opens the manifest for
    /// appending.
    pub fn open(dir: &Path) -> Result<Output> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let lock_path = dir.join(LOCK);
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|e| Error::io(&lock_path, e))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::Invalid {
                    what: "output folder",
                    message: format!(
                        "{}: another batch run is writing this folder (it holds {LOCK}); \
                         wait for it or choose another folder",
                        dir.display()
                    ),
                })
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(&lock_path, e)),
        }
        remove_partials(dir)?;
        let path = dir.join(MANIFEST);
        let manifest = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        Ok(Output {
            dir: dir.to_path_buf(),
            manifest: Mutex::new(manifest),
            serial: AtomicU64::new(0),
            _lock: lock,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes `rendered`'s files (each whole under a temporary name, then
    /// renamed), then appends its record; returns the record.
    pub fn write(
        &self,
        frame: &Frame,
        rendered: &Rendered,
        inputs: &[InputFile],
        render_ms: f64,
        worker: &str,
        mut warnings: Vec<String>,
    ) -> Result<Record> {
        let mut outputs = Vec::with_capacity(rendered.outputs.len());
        for o in &rendered.outputs {
            self.put(&o.path, &o.bytes)?;
            outputs.push(OutputFile {
                pass: o.pass.clone(),
                path: o.path.clone(),
                sha256: sha256(&o.bytes),
                bytes: o.bytes.len() as u64,
            });
        }
        warnings.extend(rendered.warnings.iter().cloned());
        let record = Record {
            key: frame.key.clone(),
            status: Status::Ok,
            settings: frame.settings.clone(),
            settings_hash: frame.settings_hash.clone(),
            scene_hash: scene_hash(&frame.settings_hash, inputs),
            inputs: inputs.to_vec(),
            outputs,
            camera: Some(rendered.camera.clone()),
            render_ms,
            worker: worker.to_string(),
            warnings,
            error: None,
        };
        self.append(&record)?;
        Ok(record)
    }

    /// Records that `frame` failed with `error`.
    pub fn fail(&self, frame: &Frame, error: &str, worker: &str) -> Result<Record> {
        let record = Record {
            key: frame.key.clone(),
            status: Status::Error,
            settings: frame.settings.clone(),
            settings_hash: frame.settings_hash.clone(),
            scene_hash: String::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            camera: None,
            render_ms: 0.0,
            worker: worker.to_string(),
            warnings: Vec::new(),
            error: Some(error.to_string()),
        };
        self.append(&record)?;
        Ok(record)
    }

    /// Appends `record` as one line, in one write.
    fn append(&self, record: &Record) -> Result<()> {
        let mut line = serde_json::to_string(record).expect("a record is plain data");
        line.push('\n');
        let path = self.dir.join(MANIFEST);
        let mut f = self.manifest.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| Error::io(&path, e))
    }

    /// `bytes` as the file `rel` of the folder: written whole under a
    /// temporary name beside it, then renamed.
    fn put(&self, rel: &Path, bytes: &[u8]) -> Result<()> {
        let path = self.dir.join(rel);
        let parent = path.parent().unwrap_or(&self.dir);
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let n = self.serial.fetch_add(1, Ordering::Relaxed);
        let tmp = parent.join(format!(".{name}{PARTIAL}{}-{n}", std::process::id()));
        let written = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, &path));
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(Error::io(&path, e));
        }
        Ok(())
    }
}

/// The hash of a frame's settings hash and of the files its input read.
fn scene_hash(settings_hash: &str, inputs: &[InputFile]) -> String {
    let mut text = settings_hash.to_string();
    for f in inputs {
        text.push('\n');
        text.push_str(&f.path.to_string_lossy());
        text.push(' ');
        text.push_str(&f.sha256);
    }
    sha256(text.as_bytes())
}

/// Removes every `.NAME.gloss-partial-…` file under `dir`.
fn remove_partials(dir: &Path) -> Result<()> {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| Error::io(&d, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::io(&d, e))?;
            let kind = entry.file_type().map_err(|e| Error::io(entry.path(), e))?;
            if kind.is_dir() {
                stack.push(entry.path());
            } else if entry.file_name().to_string_lossy().contains(PARTIAL) {
                let p = entry.path();
                std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            }
        }
    }
    Ok(())
}

/// The manifest's records, in order; a line that is not a whole record
/// (the last one of a killed run) is skipped and counted.
pub fn read_manifest(dir: &Path) -> Result<(Vec<Record>, usize)> {
    let path = dir.join(MANIFEST);
    let file = match File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), 0)),
        Err(e) => return Err(Error::io(&path, e)),
    };
    let (mut records, mut broken) = (Vec::new(), 0);
    for line in BufReader::new(file).lines() {
        let line = line.map_err(|e| Error::io(&path, e))?;
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Record>(&line) {
            Ok(r) => records.push(r),
            Err(_) => broken += 1,
        }
    }
    Ok((records, broken))
}

/// Which frames of `plan` a run must render, given the records already in
/// `dir`: those without a latest `ok` record that still holds (see the
/// module doc). Returns the frame indices, in order.
pub fn pending(plan: &Plan, dir: &Path, records: &[Record]) -> Vec<usize> {
    let mut latest: HashMap<&str, &Record> = HashMap::new();
    for r in records {
        latest.insert(r.key.as_str(), r);
    }
    let mut file_hashes: BTreeMap<PathBuf, Option<String>> = BTreeMap::new();
    let mut hash_of = |p: &Path| -> Option<String> {
        file_hashes
            .entry(p.to_path_buf())
            .or_insert_with(|| std::fs::read(p).ok().map(|b| sha256(&b)))
            .clone()
    };
    plan.frames
        .iter()
        .filter(|f| {
            let Some(r) = latest.get(f.key.as_str()) else {
                return true;
            };
            let done = r.status == Status::Ok
                && r.settings_hash == f.settings_hash
                && r.outputs.len() == f.outputs.len()
                && r.outputs.iter().zip(&f.outputs).all(|(o, (pass, path))| {
                    &o.pass == pass
                        && &o.path == path
                        && hash_of(&dir.join(path)).as_deref() == Some(o.sha256.as_str())
                })
                && r.inputs
                    .iter()
                    .all(|i| hash_of(&i.path).as_deref() == Some(i.sha256.as_str()));
            !done
        })
        .map(|f| f.index)
        .collect()
}

/// What `--verify` found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verified {
    /// Frames of the plan with no record yet, or whose settings changed since.
    pub missing: Vec<String>,
    /// Output files whose bytes have their recorded hash.
    pub good: usize,
    /// Output files missing or changed: (path, why).
    pub bad: Vec<(PathBuf, String)>,
    /// Frames whose latest record is a failure: (key, error).
    pub failed: Vec<(String, String)>,
}

/// Re-hashes every output file of the latest record of each of `plan`'s
/// frames in `dir`.
pub fn verify(plan: &Plan, dir: &Path) -> Result<Verified> {
    let (records, _) = read_manifest(dir)?;
    let mut latest: BTreeMap<&str, &Record> = BTreeMap::new();
    for r in &records {
        latest.insert(r.key.as_str(), r);
    }
    let mut v = Verified::default();
    for f in &plan.frames {
        let r = match latest.get(f.key.as_str()) {
            Some(r) if r.settings_hash == f.settings_hash => *r,
            _ => {
                v.missing.push(f.key.clone());
                continue;
            }
        };
        if r.status == Status::Error {
            v.failed
                .push((r.key.clone(), r.error.clone().unwrap_or_default()));
            continue;
        }
        for o in &r.outputs {
            let p = dir.join(&o.path);
            match std::fs::read(&p) {
                Ok(b) if sha256(&b) == o.sha256 => v.good += 1,
                Ok(_) => v
                    .bad
                    .push((o.path.clone(), "changed since it was written".into())),
                Err(e) => v.bad.push((o.path.clone(), e.to_string())),
            }
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_written_by_one_run_at_a_time_and_partials_are_swept() {
        let dir = std::env::temp_dir().join(format!("gloss-batch-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("a")).unwrap();
        std::fs::write(dir.join("a/.x.png.gloss-partial-1-0"), b"half").unwrap();
        std::fs::write(dir.join("a/x.png"), b"whole").unwrap();
        let first = Output::open(&dir).unwrap();
        assert!(!dir.join("a/.x.png.gloss-partial-1-0").exists());
        assert!(dir.join("a/x.png").exists());
        let second = Output::open(&dir).err().expect("the folder is locked");
        assert!(second.to_string().contains("another batch run"), "{second}");
        drop(first);
        Output::open(&dir).expect("free again once the first is closed");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
