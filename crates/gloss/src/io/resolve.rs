//! Where the loaders get the bytes of the files a scene names: a
//! [`Resolver`]. The command line reads the disk ([`Disk`]); Python passes
//! files it holds in memory and the browser lab passes fetched or dropped
//! files ([`Memory`]). Every loader reads through one, so none of them
//! touches the file system on its own.
//!
//! Paths are the ones the files themselves give, joined to the folder of the
//! file that names them (a mesh path to the scene file's folder, a texture
//! path to the MTL's folder, a buffer to the glTF's), exactly as on disk.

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
}

/// A reader that can also seek (what image decoders need).
pub trait ReadSeek: BufRead + Seek {}
impl<T: BufRead + Seek> ReadSeek for T {}

/// The file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct Disk;

/// Opens a regular file: a folder, a FIFO or a device is refused before it
/// is opened (a FIFO would block the load).
fn open_regular(path: &Path) -> Result<std::fs::File> {
    if path.exists() && !path.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    std::fs::File::open(path).map_err(|e| Error::io(path, e))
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
