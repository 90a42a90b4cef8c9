//! Atomic file writes: write to a temporary file beside the target, fsync, rename.
//! A crash leaves either the old file or the new one, never half of one, and writers on
//! several threads never share a temporary file. [`Staged`] does the same for a folder of
//! outputs.

use std::hash::{BuildHasher, Hasher};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// A temporary name beside `path`, unique to this call: the process id, a counter of the
/// process's writes (threads writing one path at once each get their own file) and a few
/// random bits (another process that reuses a dead one's id does not meet its leftovers).
fn temp_path(path: &Path) -> PathBuf {
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let n = WRITES.fetch_add(1, Ordering::Relaxed);
    let random = {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(n);
        h.finish() as u32
    };
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".{}-{n}-{random:08x}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Writes whatever `fill` produces into `path`, atomically.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<&std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_path(path);
    let result = (|| {
        let file = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        {
            let mut w = std::io::BufWriter::new(&file);
            fill(&mut w)?;
            w.flush()?;
        }
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes `bytes` into `path` atomically unless the file already holds exactly them, and
/// says whether it wrote. An unchanged file keeps its modification time, so whatever is
/// rebuilt from it (a Makefile rule, a fingerprinted cache) is not rebuilt for nothing.
pub fn write_atomic_if_changed(path: &Path, bytes: &[u8]) -> Result<bool> {
    match std::fs::read(path) {
        Ok(old) if old == bytes => Ok(false),
        _ => write_atomic(path, bytes).map(|()| true),
    }
}

/// A folder of outputs that appears whole or not at all: files are written into a
/// staging folder beside `out`, and [`Staged::commit`] moves each into `out` (a rename, so
/// every file is either the old one or the new one). Dropped uncommitted (an error on the
/// way), the staging folder is removed and `out` is as it was.
pub struct Staged {
    dir: PathBuf,
    out: PathBuf,
    committed: bool,
}

impl Staged {
    pub fn new(out: &Path) -> Result<Staged> {
        let dir = temp_path(out);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(Staged { dir, out: out.to_path_buf(), committed: false })
    }

    /// Where to write the output `name` until the commit.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Moves every staged file into `out` (created if missing) and removes the staging
    /// folder.
    pub fn commit(mut self) -> Result<()> {
        std::fs::create_dir_all(&self.out).map_err(|e| Error::io(&self.out, e))?;
        let entries = std::fs::read_dir(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        for entry in entries {
            let from = entry.map_err(|e| Error::io(&self.dir, e))?.path();
            let to = self.out.join(from.file_name().unwrap_or_default());
            std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
        self.committed = true;
        std::fs::remove_dir(&self.dir).map_err(|e| Error::io(&self.dir, e))
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_folder_appears_whole_on_commit_and_not_at_all_otherwise() {
        let root = std::env::temp_dir().join(format!("byoc-staged-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let out = root.join("out");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("results.json"), "old").unwrap();
        {
            let s = Staged::new(&out).unwrap();
            write_atomic(&s.path("results.json"), b"new").unwrap();
            write_atomic(&s.path("frame_00000.png"), b"png").unwrap();
            // dropped without a commit: an error on the way
        }
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "old");
        assert!(!out.join("frame_00000.png").exists());
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1, "the staging folder is gone");

        let s = Staged::new(&out).unwrap();
        write_atomic(&s.path("results.json"), b"new").unwrap();
        write_atomic(&s.path("frame_00000.png"), b"png").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "new");
        assert_eq!(std::fs::read(out.join("frame_00000.png")).unwrap(), b"png");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1, "only out/ is left");

        let fresh = root.join("fresh");
        let s = Staged::new(&fresh).unwrap();
        write_atomic(&s.path("a.txt"), b"a").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read(fresh.join("a.txt")).unwrap(), b"a");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn failed_write_keeps_the_old_file() {
        let dir = std::env::temp_dir().join(format!("byoc-fsutil-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.json");
        write_atomic(&p, b"old").unwrap();
        let r = write_atomic_with(&p, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk on fire"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "temp file left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_same_bytes_leave_the_file_untouched() {
        let dir = std::env::temp_dir().join(format!("byoc-fsutil-same-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let p = dir.join("face.glb");
        assert!(write_atomic_if_changed(&p, b"face").unwrap(), "a missing file is written");
        let made = std::fs::metadata(&p).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(!write_atomic_if_changed(&p, b"face").unwrap(), "the same bytes were written again");
        assert_eq!(std::fs::metadata(&p).unwrap().modified().unwrap(), made, "an unchanged file was touched");
        assert!(write_atomic_if_changed(&p, b"other face").unwrap());
        assert_eq!(std::fs::read(&p).unwrap(), b"other face");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "temporary files left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_write_gets_its_own_temporary_name() {
        let p = Path::new("/tmp/x/a.byoc");
        let (a, b) = (temp_path(p), temp_path(p));
        assert_ne!(a, b, "two writes in one process share {}", a.display());
        let other = std::thread::spawn(move || temp_path(p)).join().unwrap();
        assert!(other != a && other != b);
        assert_eq!(a.parent(), p.parent(), "beside the target, so the rename stays on one file system");
    }

    #[test]
    fn threads_writing_one_path_never_fail_or_tear() {
        let dir = std::env::temp_dir().join(format!("byoc-fsutil-threads-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("shared.bin");
        let writers: Vec<_> = (0..4u8)
            .map(|k| {
                let p = p.clone();
                std::thread::spawn(move || (0..50).filter(|_| write_atomic(&p, &vec![k; 64 * 1024]).is_err()).count())
            })
            .collect();
        let failed: usize = writers.into_iter().map(|t| t.join().unwrap()).sum();
        assert_eq!(failed, 0, "writes failed");
        let b = std::fs::read(&p).unwrap();
        assert!(b.len() == 64 * 1024 && b.iter().all(|&x| x == b[0]), "a torn file");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "temporary files left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
