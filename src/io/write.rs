//! Atomic output: write a temporary file beside the target, then rename, so
//! a reader never sees half a file and a failed run leaves nothing behind.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::IoError;

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut out = AtomicStream::create(path)?;
    out.write_all(bytes).map_err(|source| IoError::Write {
        file: path.display().to_string(),
        source,
    })?;
    out.commit_durable()
}

/// The temporary file beside `path` that an atomic write goes through.
fn temp_path(path: &Path) -> PathBuf {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// An output streamed to a temporary file beside the target and renamed
/// into place by [`AtomicStream::commit`]: memory stays flat for any size,
/// and a run that fails (or is dropped uncommitted) leaves nothing behind.
///
/// A target that exists and is not a regular file (`/dev/null`, a named
/// pipe, a terminal) is written directly: renaming onto it would replace
/// the device or pipe with a plain file.
pub struct AtomicStream {
    path: PathBuf,
    /// The temporary file; `None` when writing directly to a special file.
    tmp: Option<PathBuf>,
    file: Option<BufWriter<File>>,
}

impl AtomicStream {
    /// Creates the temporary file for `path` (or opens `path` itself when
    /// it is a special file).
    pub fn create(path: &Path) -> Result<Self, IoError> {
        let err = |source| IoError::Write {
            file: path.display().to_string(),
            source,
        };
        let special = std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
        let (tmp, file) = if special {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(err)?;
            (None, f)
        } else {
            let tmp = temp_path(path);
            let f = File::create(&tmp).map_err(err)?;
            (Some(tmp), f)
        };
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// Flushes and renames the temporary file onto the target: readers see
    /// the whole output or none of it. (No fsync: for streams of hundreds of
    /// megabytes it would cost more than the run; durability across a power
    /// cut is left to the OS, as for any ordinary write.)
    pub fn commit(self) -> Result<(), IoError> {
        self.finish(false)
    }

    /// As [`AtomicStream::commit`], with the data synced to disk before the
    /// rename (for small files).
    pub fn commit_durable(self) -> Result<(), IoError> {
        self.finish(true)
    }

    fn finish(mut self, sync: bool) -> Result<(), IoError> {
        let result = (|| {
            let f = self
                .file
                .take()
                .ok_or_else(|| std::io::Error::other("already committed"))?;
            let f = f.into_inner().map_err(|e| e.into_error())?;
            match &self.tmp {
                Some(tmp) => {
                    if sync {
                        f.sync_all()?;
                    }
                    std::fs::rename(tmp, &self.path)
                }
                None => Ok(()),
            }
        })();
        if let (Err(_), Some(tmp)) = (&result, &self.tmp) {
            let _ = std::fs::remove_file(tmp);
        }
        result.map_err(|source| IoError::Write {
            file: self.path.display().to_string(),
            source,
        })
    }
}

impl Drop for AtomicStream {
    fn drop(&mut self) {
        // Not committed (an error on the way): remove the partial output.
        if let (Some(_), Some(tmp)) = (self.file.take(), &self.tmp) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

impl Write for AtomicStream {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        match &mut self.file {
            Some(f) => f.write(b),
            None => Err(std::io::Error::other("already committed")),
        }
    }
    fn write_all(&mut self, b: &[u8]) -> std::io::Result<()> {
        match &mut self.file {
            Some(f) => f.write_all(b),
            None => Err(std::io::Error::other("already committed")),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.file {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

/// Where a streamed result goes: a file written atomically, or stdout.
pub enum Output {
    /// A file, renamed into place by [`Output::finish`].
    File(AtomicStream),
    /// Standard output, buffered.
    Stdout(BufWriter<std::io::Stdout>),
}

impl Output {
    /// The file at `path`, or stdout for `None` or `-`.
    pub fn open(path: Option<&Path>) -> Result<Self, IoError> {
        match path {
            Some(p) if p.as_os_str() != "-" => Ok(Output::File(AtomicStream::create(p)?)),
            _ => Ok(Output::Stdout(BufWriter::with_capacity(
                1 << 20,
                std::io::stdout(),
            ))),
        }
    }

    /// Commits the file, or flushes stdout (a closed pipe, as `head`
    /// causes, is not an error).
    pub fn finish(self) -> Result<(), IoError> {
        match self {
            Output::File(f) => f.commit(),
            Output::Stdout(mut s) => match s.flush() {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(IoError::Write {
                    file: "stdout".into(),
                    source: e,
                }),
                _ => Ok(()),
            },
        }
    }

    /// Name for error messages.
    pub fn name(&self) -> String {
        match self {
            Output::File(f) => f.path.display().to_string(),
            Output::Stdout(_) => "stdout".into(),
        }
    }
}

impl Write for Output {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::File(f) => f.write(b),
            Output::Stdout(s) => s.write(b),
        }
    }
    fn write_all(&mut self, b: &[u8]) -> std::io::Result<()> {
        match self {
            Output::File(f) => f.write_all(b),
            Output::Stdout(s) => s.write_all(b),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::File(f) => f.flush(),
            Output::Stdout(s) => s.flush(),
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_appear_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        let mut s = AtomicStream::create(&p).unwrap();
        s.write_all(b"half").unwrap();
        assert!(!p.exists());
        drop(s);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let mut s = AtomicStream::create(&p).unwrap();
        s.write_all(b"whole\n").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"whole\n");
        write_atomic(&p, b"again").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"again");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(AtomicStream::create(&dir.path().join("no/such/dir/x")).is_err());
    }

    #[test]
    fn special_files_are_written_in_place_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        // A named pipe stands in for /dev/null: a rename onto it would turn
        // it into a plain file.
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo");
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"through the pipe").unwrap();
        // Checked before joining: a replaced pipe would leave the reader waiting.
        let t = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(t.is_fifo());
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
