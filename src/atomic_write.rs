//! Writing results without ever leaving a half-written file: data goes to a temporary file in
//! the destination's directory, which is renamed over the destination only when complete.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A reserved output: the temporary file exists from [`PendingOutput::create`] on, so an
/// unwritable destination fails before any rendering work; dropping it without
/// [`PendingOutput::commit_bytes`] or [`PendingOutput::finish`] removes the temporary file.
pub struct PendingOutput {
    target: PathBuf,
    temp: PathBuf,
    file: Option<File>,
}

impl PendingOutput {
    /// Reserves `target` by creating a temporary file next to it.
    pub fn create(target: &Path) -> Result<PendingOutput> {
        if target.is_dir() {
            return Err(Error::parse(target, "is a directory, not an output file"));
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| Error::parse(target, "has no file name"))?;
        // Unique per reservation, so one process can have several pending writes to a target
        // (a progressive render's intermediate images and its final one).
        static RESERVATIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = RESERVATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temp = dir.join(format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id()));
        let file = File::create(&temp).map_err(|e| Error::io(target, e))?;
        Ok(PendingOutput {
            target: target.to_path_buf(),
            temp,
            file: Some(file),
        })
    }

    /// The temporary path (encoders that need a path write here).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// The final destination.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes `bytes` to the temporary file and renames it over the target.
    pub fn commit_bytes(mut self, bytes: &[u8]) -> Result<()> {
        let mut file = self.file.take().expect("file present until commit");
        file.write_all(bytes)
            .and_then(|_| file.sync_all())
            .map_err(|e| Error::io(&self.target, e))?;
        drop(file);
        self.finish()
    }

    /// Renames the temporary file (already filled through [`Self::temp_path`]) over the target.
    pub fn finish(mut self) -> Result<()> {
        self.file = None;
        std::fs::rename(&self.temp, &self.target).map_err(|e| Error::io(&self.target, e))?;
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for PendingOutput {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    PendingOutput::create(path)?.commit_bytes(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_target_and_abandon_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, b"old").unwrap();
        let pending = PendingOutput::create(&target).unwrap();
        assert!(pending.temp_path().exists());
        drop(pending);
        assert_eq!(
            std::fs::read(&target).unwrap(),
            b"old",
            "abandoned output leaves target intact"
        );
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temp file left behind"
        );
        write_atomically(&target, b"new").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }

    #[test]
    fn unwritable_destination_fails_at_create() {
        let err = PendingOutput::create(Path::new("/nonexistent-dir/x/out.png"))
            .err()
            .unwrap();
        assert!(err.to_string().contains("/nonexistent-dir/x/out.png"), "{err}");
    }
}
