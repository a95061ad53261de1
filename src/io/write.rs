//! Atomic output: write a temporary file beside the target, then rename, so
//! a reader never sees half a file and a failed run leaves nothing behind.

use std::io::Write;
use std::path::Path;

use super::IoError;

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let file = path.display().to_string();
    let err = |source| IoError::Write {
        file: file.clone(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// An output being built in memory and committed atomically at the end.
pub struct AtomicFile {
    path: std::path::PathBuf,
    buf: Vec<u8>,
}

impl AtomicFile {
    /// Starts an output for `path`; nothing is written until [`AtomicFile::commit`].
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            buf: Vec::new(),
        }
    }
    /// Writes the whole buffer atomically.
    pub fn commit(self) -> Result<(), IoError> {
        write_atomic(&self.path, &self.buf)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
