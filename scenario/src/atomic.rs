//! The one atomic writer of the project's outputs (summaries, sweep results and tables).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `path` through a temporary file in the same folder, synced and renamed over it:
/// `path` is then either absent, the old file, or the whole new one, never a part. A failed
/// write (a full disk) removes the temporary file, so none is left behind.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let (tmp, mut file) = create_temporary(path)?;
    let written = write(&mut file)
        .and_then(|()| file.sync_all())
        .and_then(|()| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// [`write_atomically`] for bytes already in memory.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically(path, |f| f.write_all(bytes))
}

/// A new file beside `path`, named `.NAME.PID-N.tmp` (unique within the process by `N`, across
/// processes by the PID; `create_new` refuses a name that exists all the same).
fn create_temporary(path: &Path) -> std::io::Result<(PathBuf, File)> {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let name = path
        .file_name()
        .map_or("output".into(), |n| n.to_string_lossy());
    loop {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let tmp = dir
            .unwrap_or(Path::new("."))
            .join(format!(".{name}.{}-{n}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((tmp, file)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hydro-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    #[test]
    fn replaces_the_old_file_whole_and_leaves_nothing_beside_it() {
        let d = dir("replace");
        let path = d.join("summary.json");
        std::fs::write(&path, "old").expect("old");
        write_bytes_atomically(&path, b"new").expect("writes");
        assert_eq!(std::fs::read_to_string(&path).expect("reads"), "new");
        let names: Vec<_> = std::fs::read_dir(&d).expect("dir").collect();
        assert_eq!(names.len(), 1, "a temporary file was left: {names:?}");
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_removes_the_temporary_one() {
        let d = dir("fail");
        let path = d.join("summary.json");
        std::fs::write(&path, "old").expect("old");
        let err = write_atomically(&path, |f| {
            f.write_all(b"part")?;
            Err(std::io::Error::other("disk full"))
        })
        .expect_err("fails");
        assert_eq!(err.to_string(), "disk full");
        assert_eq!(std::fs::read_to_string(&path).expect("reads"), "old");
        assert_eq!(std::fs::read_dir(&d).expect("dir").count(), 1);
    }

    #[test]
    fn the_new_file_is_readable_by_others_as_any_output() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let d = dir("mode");
            let path = d.join("results.csv");
            write_bytes_atomically(&path, b"x").expect("writes");
            let mode = std::fs::metadata(&path).expect("meta").permissions().mode();
            assert_ne!(mode & 0o044, 0, "mode {mode:o}");
        }
    }
}
