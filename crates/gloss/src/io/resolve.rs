//! Where the loaders get the bytes of the files a scene names: a
//! [`Resolver`]. The command line reads the disk ([`Disk`]); Python passes
//! files it holds in memory and the browser lab passes fetched or dropped
//! files ([`Memory`]). Every loader reads through one, so none of them
//! touches the file system on its own.
//!
//! Paths are the ones the files themselves give, joined to the folder of the
//! file that names them (a mesh path to the scene file's folder, a texture
//! path to the MTL's folder, a buffer to the glTF's), exactly as on disk.
//!
//! A [`Sandbox`] wraps any resolver and lets through only the files inside
//! one folder, for scenes from people one does not trust
//! (docs/robustness.md, "Paths and sandbox").

use std::collections::BTreeMap;
use std::io::{BufRead, Read, Seek};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use crate::error::{Error, Result};

/// The files a loader may read.
pub trait Resolver: Sync {
    /// The whole file at `path`. A file longer than `max_bytes` is an
    /// [`Error::Limit`] naming it, raised before its bytes are held.
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>>;

    /// A reader over the file at `path` (the same bounds as
    /// [`Resolver::read`]), for decoders that stop after a header: on disk
    /// it streams, so a huge image is refused before its pixels are read.
    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        Ok(Box::new(std::io::Cursor::new(self.read(path, max_bytes)?)))
    }

    /// Whether `path` names a file this resolver can read.
    fn is_file(&self, path: &Path) -> bool;

    /// Whether `path` names a folder (of which [`Resolver::list`] tells the files).
    fn is_dir(&self, path: &Path) -> bool;

    /// The files directly inside the folder `dir` (their whole paths, any order).
    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>>;

    /// One name per file, so that two paths to the same file share one
    /// decoded texture (on disk: the canonical path; in memory: the path
    /// with `.` and `..` folded).
    fn identity(&self, path: &Path) -> PathBuf {
        normalize(path)
    }

    /// Whether this resolver lets `path` be read at all: `Ok` for the
    /// plain disk and memory, a [`Sandbox`]'s refusal for a path outside
    /// its folder. Loaders that turn a missing file into a warning (an MTL
    /// library, an MTL map, a glTF image) ask first, so that a refused
    /// path is an error at its statement, never a quiet warning. A
    /// resolver that wraps another must pass this on.
    fn check(&self, path: &Path) -> Result<()> {
        let _ = path;
        Ok(())
    }

    /// The size in bytes of the file at `path` when it is known before it
    /// is read (`None`: unknown, or not a readable file): what a memory
    /// budget counts before a loader reads it (docs/robustness.md,
    /// "Budgets"). A resolver that wraps another must pass this on.
    fn size(&self, path: &Path) -> Option<u64> {
        let _ = path;
        None
    }
}

/// A reader that can also seek (what image decoders need).
pub trait ReadSeek: BufRead + Seek {}
impl<T: BufRead + Seek> ReadSeek for T {}

/// The file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct Disk;

/// Opens a regular file: a folder, a FIFO or a device is refused. The file
/// opened is what is checked, not its name, so nothing swapped in between
/// a check and the open gets through; and it is opened without blocking
/// (`O_NONBLOCK`, which a regular file's reads ignore), so opening a FIFO
/// returns at once instead of waiting for a writer.
fn open_regular(path: &Path) -> Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| Error::io(path, e))?;
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if !meta.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    Ok(file)
}

impl Resolver for Disk {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        let file = open_regular(path)?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if len > max_bytes {
            return Err(too_big(path, len, max_bytes));
        }
        let mut bytes = Vec::with_capacity(len as usize);
        // `take` bounds a file that grows while it is read.
        file.take(max_bytes + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| Error::io(path, e))?;
        if bytes.len() as u64 > max_bytes {
            return Err(too_big(path, bytes.len() as u64, max_bytes));
        }
        Ok(bytes)
    }

    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        let file = open_regular(path)?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if len > max_bytes {
            return Err(too_big(path, len, max_bytes));
        }
        Ok(Box::new(std::io::BufReader::new(file)))
    }

    fn is_file(&self, path: &Path) -> bool {
        path.is_file()
    }

    fn is_dir(&self, path: &Path) -> bool {
        path.is_dir()
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        Ok(std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .collect())
    }

    fn identity(&self, path: &Path) -> PathBuf {
        std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
    }

    fn size(&self, path: &Path) -> Option<u64> {
        std::fs::metadata(path)
            .ok()
            .filter(|m| m.is_file())
            .map(|m| m.len())
    }
}

/// Files held in memory, by path: what a notebook or a web page hands over.
///
/// ```
/// use gloss::resolve::{Memory, Resolver};
/// let mut files = Memory::new();
/// files.insert("models/box.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec());
/// assert!(files.is_file("models/./box.obj".as_ref()));
/// assert_eq!(files.read("models/box.obj".as_ref(), 1 << 20).unwrap().len(), 32);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Memory {
    files: BTreeMap<PathBuf, Arc<[u8]>>,
}

impl Memory {
    /// No files.
    pub fn new() -> Memory {
        Memory::default()
    }

    /// Adds (or replaces) the file at `path`.
    pub fn insert(&mut self, path: impl AsRef<Path>, bytes: impl Into<Arc<[u8]>>) {
        self.files.insert(normalize(path.as_ref()), bytes.into());
    }

    /// The paths held, folded, in order.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.files.keys().map(PathBuf::as_path)
    }
}

impl Resolver for Memory {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        let bytes = self.files.get(&normalize(path)).ok_or_else(|| Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no such file among the files given",
            ),
        })?;
        if bytes.len() as u64 > max_bytes {
            return Err(too_big(path, bytes.len() as u64, max_bytes));
        }
        Ok(bytes.to_vec())
    }

    fn is_file(&self, path: &Path) -> bool {
        self.files.contains_key(&normalize(path))
    }

    fn size(&self, path: &Path) -> Option<u64> {
        self.files.get(&normalize(path)).map(|b| b.len() as u64)
    }

    fn is_dir(&self, path: &Path) -> bool {
        let dir = normalize(path);
        self.files.keys().any(|p| p.parent() == Some(dir.as_path()))
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let dir = normalize(dir);
        Ok(self
            .files
            .keys()
            .filter(|p| p.parent() == Some(dir.as_path()))
            .cloned()
            .collect())
    }
}

/// A resolver that reads only the files inside one folder, the sandbox
/// root (the folder of the scene file that names them): for scenes, models
/// and libraries from elsewhere (docs/robustness.md, "Paths and sandbox").
///
/// Every path is checked before the inner resolver reads, opens, tests or
/// lists it:
/// - lexically: `.` and `..` folded ([`normalize`]), it must lie under the
///   root: an absolute path elsewhere, or one that climbs out with `..`,
///   is refused;
/// - as the inner resolver names the file ([`Resolver::identity`]: on
///   disk the canonical path, every symbolic link followed): a path that
///   leads out of the root's own canonical path is refused, so a symbolic
///   link inside the folder cannot reach outside it.
///
/// The disk reads only regular files in every mode (a device or a FIFO is
/// refused before it is opened). A refusal is an [`Error::Io`] naming the
/// path with [`std::io::ErrorKind::PermissionDenied`]; the loaders report
/// it at the key or statement that named the file.
///
/// ```
/// use gloss::resolve::{Memory, Resolver, Sandbox};
/// let mut files = Memory::new();
/// files.insert("scene/box.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec());
/// files.insert("secret.txt", b"no".to_vec());
/// let sandbox = Sandbox::new(files, "scene");
/// assert!(sandbox.read("scene/box.obj".as_ref(), 1 << 20).is_ok());
/// let e = sandbox.read("scene/../secret.txt".as_ref(), 1 << 20).unwrap_err();
/// assert!(e.to_string().contains("outside the sandbox folder"), "{e}");
/// ```
///
/// The check is made when a file is opened; a folder whose files another
/// process changes while the scene loads (a link swapped in between the
/// check and the read) is outside what it guards against.
#[derive(Clone, Debug)]
pub struct Sandbox<R> {
    inner: R,
    /// The root, folded; "" for the current folder.
    root: PathBuf,
    /// The root as the inner resolver names it (canonical on disk).
    real_root: PathBuf,
}

impl<R: Resolver> Sandbox<R> {
    /// The files of `inner` inside the folder `root` (an empty path is
    /// the current folder).
    pub fn new(inner: R, root: impl AsRef<Path>) -> Sandbox<R> {
        let root = normalize(root.as_ref());
        let at = if root.as_os_str().is_empty() {
            Path::new(".")
        } else {
            root.as_path()
        };
        let real_root = normalize(&inner.identity(at));
        Sandbox {
            inner,
            root,
            real_root,
        }
    }

    /// The sandbox for the scene (or model) file `file`: the files of
    /// `inner` inside the file's own folder.
    pub fn for_file(inner: R, file: &Path) -> Sandbox<R> {
        Sandbox::new(inner, file.parent().unwrap_or(Path::new("")))
    }

    /// The root folder, folded.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The resolver it reads through.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    fn refuse(&self, path: &Path, why: &str) -> Error {
        let root = match self.root.as_os_str().is_empty() {
            true => ".".to_string(),
            false => self.root.display().to_string(),
        };
        Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::PermissionDenied,
                format!(
                    "{why}, outside the sandbox folder {root} (a sandboxed scene reads only the \
                     files inside its own folder)"
                ),
            ),
        )
    }

    fn allowed(&self, path: &Path) -> Result<()> {
        let folded = normalize(path);
        let inside = folded
            .strip_prefix(&self.root)
            .is_ok_and(|rest| rest.components().all(|c| matches!(c, Component::Normal(_))));
        if !inside {
            // A reference joined to the root that folds out of it climbed
            // with `..`; one that never started there is absolute.
            let under_root = !self.root.as_os_str().is_empty() && path.starts_with(&self.root);
            let why = if path.has_root() && !under_root {
                "an absolute path"
            } else {
                "a path that climbs out with '..'"
            };
            return Err(self.refuse(path, why));
        }
        // The file (or folder, or device) as the inner resolver knows it;
        // a missing file, which the disk names as it is given, is left to
        // the read, which says so.
        let real = normalize(&self.inner.identity(path));
        let known = real != folded || self.inner.is_file(path) || self.inner.is_dir(path);
        if known && !real.starts_with(&self.real_root) {
            return Err(self.refuse(path, "a symbolic link that leads"));
        }
        Ok(())
    }
}

impl<R: Resolver> Resolver for Sandbox<R> {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        self.allowed(path)?;
        self.inner.read(path, max_bytes)
    }

    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        self.allowed(path)?;
        self.inner.open(path, max_bytes)
    }

    fn is_file(&self, path: &Path) -> bool {
        self.allowed(path).is_ok() && self.inner.is_file(path)
    }

    fn is_dir(&self, path: &Path) -> bool {
        self.allowed(path).is_ok() && self.inner.is_dir(path)
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        self.allowed(dir)?;
        Ok(self
            .inner
            .list(dir)?
            .into_iter()
            .filter(|p| self.allowed(p).is_ok())
            .collect())
    }

    fn identity(&self, path: &Path) -> PathBuf {
        self.inner.identity(path)
    }

    fn check(&self, path: &Path) -> Result<()> {
        self.inner.check(path)?;
        self.allowed(path)
    }

    fn size(&self, path: &Path) -> Option<u64> {
        self.allowed(path).ok()?;
        self.inner.size(path)
    }
}

impl<R: Resolver + ?Sized> Resolver for &R {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        (**self).read(path, max_bytes)
    }

    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        (**self).open(path, max_bytes)
    }

    fn is_file(&self, path: &Path) -> bool {
        (**self).is_file(path)
    }

    fn is_dir(&self, path: &Path) -> bool {
        (**self).is_dir(path)
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        (**self).list(dir)
    }

    fn size(&self, path: &Path) -> Option<u64> {
        (**self).size(path)
    }

    fn identity(&self, path: &Path) -> PathBuf {
        (**self).identity(path)
    }

    fn check(&self, path: &Path) -> Result<()> {
        (**self).check(path)
    }
}

/// `path` with `.` dropped and `..` folded into its parent (lexically; a
/// leading `..` stays), so that `a/./b/../c` and `a/c` are one file.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn too_big(path: &Path, len: u64, max: u64) -> Error {
    Error::Limit(format!(
        "{}: {len} bytes; a file of this kind may be at most {max} bytes",
        path.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_files_fold_dots_and_list_by_folder() {
        let mut m = Memory::new();
        m.insert("scene/a.obj", vec![1, 2, 3]);
        m.insert("scene/tex/wood.png", vec![4]);
        m.insert("./scene/sky_px.png", vec![5]);
        assert!(m.is_file(Path::new("scene/tex/../a.obj")));
        assert!(!m.is_file(Path::new("scene/b.obj")));
        assert!(m.is_dir(Path::new("scene")));
        assert!(m.is_dir(Path::new("scene/tex/")));
        assert!(!m.is_dir(Path::new("scene/a.obj")));
        let mut l = m.list(Path::new("scene")).unwrap();
        l.sort();
        assert_eq!(
            l,
            [
                PathBuf::from("scene/a.obj"),
                PathBuf::from("scene/sky_px.png")
            ]
        );
        assert_eq!(m.read(Path::new("scene/a.obj"), 3).unwrap(), [1, 2, 3]);
        assert!(matches!(
            m.read(Path::new("scene/a.obj"), 2),
            Err(Error::Limit(_))
        ));
        let e = m.read(Path::new("scene/none.obj"), 9).unwrap_err();
        assert!(e.to_string().contains("scene/none.obj"), "{e}");
        assert_eq!(
            normalize(Path::new("../x/./y/../z")),
            PathBuf::from("../x/z")
        );
    }

    #[test]
    fn disk_refuses_a_file_past_the_bound_before_reading_it() {
        let dir = std::env::temp_dir().join(format!("gloss-resolve-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.bin");
        std::fs::write(&p, [0u8; 100]).unwrap();
        assert_eq!(Disk.read(&p, 100).unwrap().len(), 100);
        assert!(matches!(Disk.read(&p, 99), Err(Error::Limit(_))));
        assert!(Disk.is_file(&p) && Disk.is_dir(&dir) && !Disk.is_file(&dir));
        assert_eq!(Disk.list(&dir).unwrap(), [p.clone()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
