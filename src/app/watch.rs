//! `replan --watch`: a folder of dive logs watched with the `notify` crate
//! (inotify, FSEvents, ReadDirectoryChanges: the OS says when a file
//! lands, nothing polls), a callback run each time the folder's listing
//! changed and then stayed quiet for a moment, and a clean stop on SIGINT
//! or SIGTERM (the `ctrlc` handler, its "termination" feature).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::{Duration, SystemTime};

use notify::{RecursiveMode, Watcher};

use super::AppError;

/// How long the folder must stay quiet after an event before the callback
/// runs: a basestation writes a dive's files one after the other, in
/// pieces, and one re-plan per dive is wanted, not one per write.
pub const SETTLE: Duration = Duration::from_millis(400);

/// What a watched folder holds: per dive file, its size and modification
/// time.
type Listing = BTreeMap<PathBuf, (u64, Option<SystemTime>)>;

/// The extensions of dive files: the rest of the folder (a plan written
/// there, temporaries, notes) re-plans nothing, or a plan written into
/// the watched folder would re-plan for ever.
const DIVE_EXTENSIONS: [&str; 9] = ["nc", "eng", "log", "dbd", "ebd", "sbd", "tbd", "mbd", "nbd"];

fn is_dive_file(p: &Path) -> bool {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .is_some_and(|e| DIVE_EXTENSIONS.contains(&e.as_str()))
        && !p
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
}

fn listing(dir: &Path) -> Listing {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter(|e| is_dive_file(&e.path()))
                .filter_map(|e| {
                    let m = e.metadata().ok()?;
                    m.is_file()
                        .then(|| (e.path(), (m.len(), m.modified().ok())))
                })
                .collect()
        })
        .unwrap_or_default()
}

enum Msg {
    Fs,
    Stop,
}

/// Runs `on_change` once now and again each time the files in `dir`
/// change (after [`SETTLE`] of quiet), until SIGINT or SIGTERM, after
/// which it returns `Ok` (a run of `on_change` under way is finished
/// first, so its outputs are whole). An error of the watcher itself (the
/// folder gone, no inotify watch left) ends the watch with that error.
pub fn watch(dir: &Path, mut on_change: impl FnMut()) -> Result<(), AppError> {
    let (tx, rx) = channel();
    let fs_tx = tx.clone();
    let mut watcher = notify::recommended_watcher(move |res: notify::Result<notify::Event>| {
        if res.is_ok() {
            let _ = fs_tx.send(Msg::Fs);
        }
    })
    .map_err(|e| watch_error(dir, e))?;
    watcher
        .watch(dir, RecursiveMode::NonRecursive)
        .map_err(|e| watch_error(dir, e))?;
    // SIGINT/SIGTERM end the watch between two re-plans; the first handler
    // of the process wins (ctrlc refuses a second), so this one is set
    // before any output registers the temporaries' clean-up handler.
    ctrlc::set_handler(move || {
        let _ = tx.send(Msg::Stop);
    })
    .map_err(|e| AppError::Argument {
        flag: "--watch".into(),
        message: format!("cannot catch SIGINT/SIGTERM: {e}"),
    })?;
    let mut seen = listing(dir);
    on_change();
    loop {
        match rx.recv() {
            Ok(Msg::Stop) | Err(_) => return Ok(()),
            Ok(Msg::Fs) => {}
        }
        // Quiet for SETTLE: every event in the meantime restarts it.
        loop {
            match rx.recv_timeout(SETTLE) {
                Ok(Msg::Fs) => continue,
                Ok(Msg::Stop) | Err(RecvTimeoutError::Disconnected) => return Ok(()),
                Err(RecvTimeoutError::Timeout) => break,
            }
        }
        let now = listing(dir);
        if now != seen {
            seen = now;
            on_change();
        }
    }
}

fn watch_error(dir: &Path, e: notify::Error) -> AppError {
    AppError::Unreadable {
        flag: "--logs".into(),
        message: format!("{}: cannot watch: {e}", dir.display()),
    }
}
