//! One Symbolica thread at a time, across threads and processes.
//!
//! Without a licence key Symbolica runs in restricted mode, which allows one Symbolica thread
//! per user: a second thread using it at the same time aborts its process, whether that thread
//! is in the same process (parallel tests) or in another one (two build scripts that cargo runs
//! at once, two `js10 generate` in two terminals). The allowance is released when the thread
//! that used Symbolica exits. So every job runs on a fresh thread that exits when the job is
//! done, and the jobs of all processes of this user take turns through an advisory file lock
//! (`codegen-symbolica-<user>.lock` in the temporary directory), held while the thread runs.

use std::fs::{File, OpenOptions, TryLockError};
use std::path::PathBuf;
use std::sync::Mutex;

/// Serializes the jobs of this process (the file lock is per open file, not per thread).
static IN_PROCESS: Mutex<()> = Mutex::new(());

/// Why a job did not run.
#[derive(Debug)]
pub enum WorkerError {
    /// The lock file could not be opened or locked.
    Lock { path: PathBuf, source: std::io::Error },
    /// The thread could not be started, or it panicked (a generator bug).
    Thread,
}

impl std::fmt::Display for WorkerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorkerError::Lock { path, source } => write!(f, "cannot lock {} (Symbolica's one-thread allowance): {source}", path.display()),
            WorkerError::Thread => f.write_str("internal error: the Symbolica worker thread failed"),
        }
    }
}

impl std::error::Error for WorkerError {}

/// Runs `f` on a fresh Symbolica thread once no other thread of this user's processes is using
/// Symbolica, and returns its result. `waiting` is called once, with the lock file's path, if
/// another process holds the lock (to say what the caller waits for).
pub fn on_symbolica_thread<R: Send + 'static>(
    f: impl FnOnce() -> R + Send + 'static,
    waiting: &dyn Fn(&std::path::Path),
) -> Result<R, WorkerError> {
    // A poisoned mutex only means an earlier job panicked; the lock itself is still sound.
    let _in_process = IN_PROCESS.lock().unwrap_or_else(|p| p.into_inner());
    let path = lock_path();
    let file = lock_file(&path, waiting)?;
    let result = std::thread::Builder::new().name("symbolica".into()).spawn(f).map_err(|_| WorkerError::Thread)?.join();
    // The thread has exited, so its allowance is free again: let the next process in.
    drop(file);
    result.map_err(|_| WorkerError::Thread)
}

fn lock_file(path: &std::path::Path, waiting: &dyn Fn(&std::path::Path)) -> Result<File, WorkerError> {
    let fail = |source| WorkerError::Lock { path: path.to_path_buf(), source };
    let file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path).map_err(fail)?;
    match file.try_lock() {
        Ok(()) => return Ok(file),
        Err(TryLockError::WouldBlock) => waiting(path),
        Err(TryLockError::Error(e)) => return Err(fail(e)),
    }
    file.lock().map_err(fail)?;
    Ok(file)
}

/// The one line a caller prints while it waits (see [`say`]).
pub fn say_waiting(path: &std::path::Path) {
    say(&format!("waiting for another process's Symbolica work to finish (lock {})", path.display()));
}

/// A progress line: a `cargo:warning` in a build script (cargo shows those; it hides a build
/// script's stderr), stderr elsewhere (the CLI keeps its output on stdout apart).
pub fn say(line: &str) {
    if in_build_script() {
        println!("cargo:warning=codegen: {line}");
    } else {
        eprintln!("{line}");
    }
}

/// Cargo sets these for build scripts only.
fn in_build_script() -> bool {
    ["OUT_DIR", "TARGET", "NUM_JOBS"].iter().all(|v| std::env::var_os(v).is_some())
}

/// The per-user lock file: Symbolica's allowance is per user, so is the lock.
pub fn lock_path() -> PathBuf {
    std::env::temp_dir().join(format!("codegen-symbolica-{}.lock", user_tag()))
}

#[cfg(unix)]
fn user_tag() -> String {
    use std::os::unix::fs::MetadataExt;
    // The owner of this process's /proc entry is its user (Linux); else the home directory's.
    let uid = std::fs::metadata("/proc/self").or_else(|_| std::fs::metadata(std::env::var_os("HOME").unwrap_or_default())).map(|m| m.uid());
    match uid {
        Ok(uid) => uid.to_string(),
        Err(_) => std::env::var("USER").unwrap_or_else(|_| "user".into()),
    }
}

#[cfg(not(unix))]
fn user_tag() -> String {
    std::env::var("USERNAME").unwrap_or_else(|_| "user".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_from_many_threads_take_turns() {
        let handles: Vec<_> = (0..4).map(|i| std::thread::spawn(move || on_symbolica_thread(move || i * 2, &|_| {}).unwrap())).collect();
        let results: Vec<i32> = handles.into_iter().map(|h| h.join().unwrap()).collect();
        assert_eq!(results, [0, 2, 4, 6]);
    }

    #[test]
    fn a_panicking_job_is_an_error_and_the_next_one_runs() {
        assert!(matches!(on_symbolica_thread(|| panic!("job"), &|_| {}), Err(WorkerError::Thread)));
        assert_eq!(on_symbolica_thread(|| 7, &|_| {}).unwrap(), 7);
    }

    #[test]
    fn the_lock_is_per_user_in_the_temporary_directory() {
        let p = lock_path();
        assert!(p.starts_with(std::env::temp_dir()));
        assert!(p.file_name().unwrap().to_string_lossy().starts_with("codegen-symbolica-"));
    }
}
