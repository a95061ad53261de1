//! Atomic output: write a temporary file beside the target, then rename, so
//! a reader never sees half a file and a failed run leaves nothing behind.
//!
//! Temporaries are `tempfile` [`NamedTempFile`]s named
//! `.glider-plan-<name>.<random>.tmp-<pid>` (the target's name cut to 40
//! characters, so a 255-byte file name still has room). They are removed
//! when a run fails, when it is interrupted by SIGINT, SIGTERM or SIGHUP (a
//! `ctrlc` handler), and, for a run killed outright, by the next run that
//! writes to the same folder (a leftover whose process is gone).
//! [`Outputs`] commits the several files of one run together.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tempfile::NamedTempFile;

use super::IoError;

/// What every temporary's name starts with.
const TEMP_PREFIX: &str = ".glider-plan-";
/// What it carries before the owner's process id.
const TEMP_PID_TAG: &str = ".tmp-";
/// Characters of the target's name kept in a temporary's name.
const TEMP_NAME_CHARS: usize = 40;

/// Temporaries of this process not yet committed, for the signal handler.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: std::sync::Once = std::sync::Once::new();

/// Removes every live temporary (called on SIGINT/SIGTERM/SIGHUP).
fn remove_live_temporaries() {
    if let Ok(live) = LIVE.lock() {
        for p in live.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

fn register(p: &Path) {
    HANDLER.call_once(|| {
        // A library caller may have its own handler: then ctrlc refuses and
        // cleanup is the caller's (the next run still removes leftovers).
        let _ = ctrlc::set_handler(|| {
            remove_live_temporaries();
            std::process::exit(130);
        });
    });
    if let Ok(mut live) = LIVE.lock() {
        live.push(p.to_path_buf());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut live) = LIVE.lock() {
        live.retain(|q| q != p);
    }
}

/// The folder a target's temporary goes in.
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The owner's pid of a temporary named by this module, if `name` is one.
fn temp_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(TEMP_PREFIX)?;
    let (_, pid) = rest.rsplit_once(TEMP_PID_TAG)?;
    pid.parse().ok()
}

/// Removes temporaries in `dir` left by runs that were killed (their
/// process no longer exists). Only names this module makes are touched.
pub fn remove_leftovers(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = temp_owner(&name.to_string_lossy()) else {
            continue;
        };
        let alive = pid == me || Path::new(&format!("/proc/{pid}")).exists();
        if !alive && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// A new temporary beside `path`.
fn temporary_for(path: &Path) -> std::io::Result<NamedTempFile> {
    let dir = folder_of(path);
    remove_leftovers(&dir);
    let name: String = path
        .file_name()
        .map(|n| n.to_string_lossy().chars().take(TEMP_NAME_CHARS).collect())
        .unwrap_or_else(|| "out".into());
    // 0666 less the user's umask (the open applies it), as any program's
    // new file: tempfile's own 0600 would hide a plan from a shared
    // basestation account or web folder.
    let t = tempfile::Builder::new()
        .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666))
        .prefix(&format!("{TEMP_PREFIX}{name}."))
        .suffix(&format!("{TEMP_PID_TAG}{}", std::process::id()))
        .rand_bytes(6)
        .tempfile_in(&dir)?;
    register(t.path());
    Ok(t)
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut out = AtomicStream::create(path)?;
    out.write_all(bytes).map_err(|source| IoError::Write {
        file: path.display().to_string(),
        source,
    })?;
    out.commit_durable()
}

/// Where an [`AtomicStream`] writes.
enum Sink {
    /// A temporary renamed onto the target at commit.
    Temp(BufWriter<NamedTempFile>),
    /// `/dev/null`, written in place.
    Direct(BufWriter<File>),
}

/// An output streamed to a temporary file beside the target and renamed
/// into place by [`AtomicStream::commit`]: memory stays flat for any size,
/// and a run that fails (or is dropped uncommitted) leaves nothing behind.
///
/// A target is a regular file or a new name; `/dev/null` is written in
/// place (discarding the output). Anything else that is not a regular
/// file - a named pipe, a device, a socket, a folder, anything under /dev
/// or /proc - is refused at once: opening a pipe blocks until a reader
/// comes, and a rename would replace the device or pipe with a plain file.
pub struct AtomicStream {
    path: PathBuf,
    sink: Option<Sink>,
}

/// The one special file an output may be.
fn is_null(path: &Path) -> bool {
    path == Path::new("/dev/null")
}

/// Why `path` cannot be an output, if it cannot: it exists and is not a
/// regular file, or it lies under /dev or /proc (`/dev/stdout` is a link
/// to whatever stdout is). Only `stat`: nothing is opened.
fn not_an_output(path: &Path) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    if is_null(path) {
        return None;
    }
    let meta = std::fs::metadata(path);
    match meta.as_ref().map(|m| m.file_type()) {
        Ok(t) if t.is_dir() => Some("is a folder"),
        Ok(t) if t.is_fifo() => Some("is a named pipe (FIFO), not a regular file"),
        Ok(t) if t.is_char_device() || t.is_block_device() => {
            Some("is a device, not a regular file")
        }
        Ok(t) if t.is_socket() => Some("is a socket, not a regular file"),
        Ok(t) if !t.is_file() => Some("is not a regular file"),
        _ if path.starts_with("/dev") || path.starts_with("/proc") => {
            Some("lies under /dev or /proc: outputs are regular files")
        }
        _ => None,
    }
}

/// Whether `path` is written in place rather than replaced.
fn is_special(path: &Path) -> bool {
    is_null(path)
}

impl AtomicStream {
    /// Creates the temporary file for `path` (or opens `path` itself when
    /// it is a special file). A folder, a missing folder or an unwritable
    /// one is an error here, before any work.
    pub fn create(path: &Path) -> Result<Self, IoError> {
        let err = |source| IoError::Write {
            file: path.display().to_string(),
            source,
        };
        if let Some(why) = not_an_output(path) {
            return Err(err(std::io::Error::other(why)));
        }
        let sink = if is_special(path) {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(err)?;
            Sink::Direct(BufWriter::with_capacity(1 << 20, f))
        } else {
            let meta = std::fs::metadata(path);
            if meta.is_ok_and(|m| m.permissions().readonly()) {
                return Err(err(std::io::Error::from(
                    std::io::ErrorKind::PermissionDenied,
                )));
            }
            Sink::Temp(BufWriter::with_capacity(
                1 << 20,
                temporary_for(path).map_err(err)?,
            ))
        };
        Ok(Self {
            path: path.to_path_buf(),
            sink: Some(sink),
        })
    }

    /// The target's path.
    pub fn path(&self) -> &Path {
        &self.path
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

    /// Flushes (and with `sync` syncs) the data: every write error shows
    /// here, before any rename.
    fn flush_all(&mut self, sync: bool) -> std::io::Result<()> {
        match &mut self.sink {
            Some(Sink::Temp(w)) => {
                w.flush()?;
                if sync {
                    w.get_ref().as_file().sync_all()?;
                }
                Ok(())
            }
            Some(Sink::Direct(w)) => w.flush(),
            None => Err(std::io::Error::other("already committed")),
        }
    }

    /// Renames a flushed temporary onto the target.
    fn persist(&mut self) -> std::io::Result<()> {
        match self.sink.take() {
            Some(Sink::Temp(w)) => {
                let t = w.into_inner().map_err(|e| e.into_error())?;
                let tmp = t.path().to_path_buf();
                let r = t.persist(&self.path).map(|_| ()).map_err(|e| {
                    // `e.file` drops here and removes the temporary.
                    e.error
                });
                unregister(&tmp);
                r
            }
            Some(Sink::Direct(_)) => Ok(()),
            None => Err(std::io::Error::other("already committed")),
        }
    }

    fn finish(mut self, sync: bool) -> Result<(), IoError> {
        let result = self.flush_all(sync).and_then(|_| self.persist());
        result.map_err(|source| IoError::Write {
            file: self.path.display().to_string(),
            source,
        })
    }
}

impl Drop for AtomicStream {
    fn drop(&mut self) {
        // Not committed (an error on the way): the NamedTempFile removes
        // the partial output as it drops.
        if let Some(Sink::Temp(w)) = &self.sink {
            unregister(w.get_ref().path());
        }
    }
}

impl Write for AtomicStream {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        match &mut self.sink {
            Some(Sink::Temp(w)) => w.write(b),
            Some(Sink::Direct(w)) => w.write(b),
            None => Err(std::io::Error::other("already committed")),
        }
    }
    fn write_all(&mut self, b: &[u8]) -> std::io::Result<()> {
        match &mut self.sink {
            Some(Sink::Temp(w)) => w.write_all(b),
            Some(Sink::Direct(w)) => w.write_all(b),
            None => Err(std::io::Error::other("already committed")),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Some(Sink::Temp(w)) => w.flush(),
            Some(Sink::Direct(w)) => w.flush(),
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

/// Handle of one file reserved in an [`Outputs`] set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputId(usize);

/// The output files of one run, committed together: either every file is
/// replaced or none is changed.
///
/// Reserve every output before the work ([`Outputs::reserve`] checks that
/// it can be written, is not a folder, is not reserved twice and is not one
/// of the run's inputs declared with [`Outputs::input`], and opens its
/// temporary); write into them ([`Outputs::stream`], [`Outputs::put`]);
/// then [`Outputs::commit`] flushes every temporary (so a full disk fails
/// before anything is renamed) and renames them all onto their targets.
/// Dropping the set uncommitted (an error on the way) removes the
/// temporaries and leaves every target as it was.
///
/// ```no_run
/// # use glider_plan::io::write::Outputs;
/// # use std::path::Path;
/// let mut outs = Outputs::new();
/// outs.input(Path::new("mission.json"));
/// let plan = outs.reserve("--output", Path::new("plan.json"))?;
/// let map = outs.reserve("--geojson", Path::new("route.geojson"))?;
/// // ... the work ...
/// outs.put(plan, b"{}\n")?;
/// outs.put(map, b"{}\n")?;
/// outs.commit()?;
/// # Ok::<(), glider_plan::io::IoError>(())
/// ```
#[derive(Default)]
pub struct Outputs {
    inputs: Vec<PathBuf>,
    files: Vec<(String, AtomicStream)>,
}

/// True when `a` and `b` name the same existing file (hard links and
/// other spellings included).
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// A refused output path, as an error naming the flag and the file.
fn refused(flag: &str, path: &Path, why: String) -> IoError {
    IoError::Write {
        file: format!("{flag} {}", path.display()),
        source: std::io::Error::other(why),
    }
}

impl Outputs {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares a file the run reads: no output may be it (compared by
    /// device and inode, so another spelling or a hard link is caught).
    pub fn input(&mut self, path: &Path) -> &mut Self {
        self.inputs.push(path.to_path_buf());
        self
    }

    /// Reserves the output `path` (given by `flag`, which names it in
    /// errors) and opens its temporary.
    pub fn reserve(&mut self, flag: &str, path: &Path) -> Result<OutputId, IoError> {
        let special = is_special(path);
        if !special {
            if let Some(i) = self.inputs.iter().find(|i| same_file(i, path)) {
                return Err(refused(
                    flag,
                    path,
                    format!("is the input {}; refusing to overwrite it", i.display()),
                ));
            }
            if let Some((f, _)) = self
                .files
                .iter()
                .find(|(_, s)| s.path == path || same_file(&s.path, path))
            {
                return Err(refused(flag, path, format!("is also the output of {f}")));
            }
        }
        let s = AtomicStream::create(path)?;
        self.files.push((flag.to_string(), s));
        Ok(OutputId(self.files.len() - 1))
    }

    /// Reserves `path` if there is one (a convenience for optional flags).
    pub fn reserve_opt(
        &mut self,
        flag: &str,
        path: Option<&Path>,
    ) -> Result<Option<OutputId>, IoError> {
        path.map(|p| self.reserve(flag, p)).transpose()
    }

    /// The stream of a reserved file, for writing in pieces.
    pub fn stream(&mut self, id: OutputId) -> &mut AtomicStream {
        &mut self.files[id.0].1
    }

    /// Writes `bytes` to a reserved file.
    pub fn put(&mut self, id: OutputId, bytes: &[u8]) -> Result<(), IoError> {
        let s = &mut self.files[id.0].1;
        s.write_all(bytes).map_err(|source| IoError::Write {
            file: s.path.display().to_string(),
            source,
        })
    }

    /// Flushes and syncs every file, then renames them all into place.
    /// Inputs declared after a file was reserved are checked here, before
    /// any rename.
    pub fn commit(mut self) -> Result<(), IoError> {
        for (flag, s) in self.files.iter().filter(|(_, s)| !is_special(&s.path)) {
            if let Some(i) = self.inputs.iter().find(|i| same_file(i, &s.path)) {
                return Err(refused(
                    flag,
                    &s.path,
                    format!("is the input {}; refusing to overwrite it", i.display()),
                ));
            }
        }
        for (_, s) in &mut self.files {
            s.flush_all(true).map_err(|source| IoError::Write {
                file: s.path.display().to_string(),
                source,
            })?;
        }
        for (_, s) in &mut self.files {
            s.persist().map_err(|source| IoError::Write {
                file: s.path.display().to_string(),
                source,
            })?;
        }
        Ok(())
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
        assert!(AtomicStream::create(dir.path()).is_err());
        assert!(
            LIVE.lock()
                .unwrap()
                .iter()
                .all(|l| !l.starts_with(dir.path()))
        );
    }

    #[test]
    fn temporaries_are_named_short_and_leftovers_removed() {
        let dir = tempfile::tempdir().unwrap();
        let long = "n".repeat(245) + ".csv";
        let p = dir.path().join(&long);
        let s = AtomicStream::create(&p).unwrap();
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 1);
        let n = &names[0];
        assert!(
            n.starts_with(&format!(".glider-plan-{}.", &long[..40])),
            "{n}"
        );
        assert!(n.ends_with(&format!(".tmp-{}", std::process::id())), "{n}");
        assert!(n.len() < 80, "{n}");
        s.commit().unwrap();
        assert!(p.exists());
        // A dead run's leftover goes; a live one's and other files stay.
        let dead = dir.path().join(".glider-plan-x.csv.abcdef.tmp-999999999");
        let live = dir.path().join(format!(
            ".glider-plan-y.csv.abcdef.tmp-{}",
            std::process::id()
        ));
        let other = dir.path().join(".glider-plan-notes");
        for f in [&dead, &live, &other] {
            std::fs::write(f, b"x").unwrap();
        }
        write_atomic(&dir.path().join("z"), b"z").unwrap();
        assert!(!dead.exists());
        assert!(live.exists() && other.exists());
    }

    #[test]
    fn an_output_set_commits_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.json");
        let b = dir.path().join("b.json");
        std::fs::write(&a, b"old a").unwrap();
        let mut o = Outputs::new();
        o.input(&dir.path().join("in.json"));
        let ia = o.reserve("--output", &a).unwrap();
        let ib = o.reserve("--plot", &b).unwrap();
        o.put(ia, b"new a").unwrap();
        drop(o);
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists());
        let mut o = Outputs::new();
        let ia = o.reserve("--output", &a).unwrap();
        let ib2 = o.reserve("--plot", &b).unwrap();
        assert_eq!(ib, ib2);
        let e = o.reserve("--geojson", &a).unwrap_err().to_string();
        assert!(e.contains("--geojson") && e.contains("--output"), "{e}");
        o.put(ia, b"new a").unwrap();
        o.put(ib2, b"new b").unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(std::fs::read(&b).unwrap(), b"new b");
        // An input is never an output, however it is spelled.
        let mut o = Outputs::new();
        o.input(&a);
        let twin = dir.path().join(".").join("a.json");
        let e = o.reserve("--output", &twin).unwrap_err().to_string();
        assert!(e.contains("refusing to overwrite"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn devices_pipes_and_folders_are_refused_at_once() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo");
        // No reader: an open would block here for ever.
        let e = write_atomic(&fifo, b"never").unwrap_err().to_string();
        assert!(e.contains("named pipe") && e.contains("pipe"), "{e}");
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
        let e = write_atomic(dir.path(), b"x").unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        for dev in ["/dev/full", "/dev/zero", "/dev/stdout"] {
            if Path::new(dev).exists() {
                let e = write_atomic(Path::new(dev), b"x").unwrap_err().to_string();
                assert!(e.contains(dev), "{e}");
            }
        }
        // /dev/null still takes (and discards) an output.
        write_atomic(Path::new("/dev/null"), b"gone").unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
