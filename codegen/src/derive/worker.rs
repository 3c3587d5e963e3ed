//! One thread for all Symbolica work.
//!
//! Without a licence key Symbolica runs in restricted mode, which allows one Symbolica thread
//! per user: a second thread using it at the same time aborts the process (as parallel tests
//! or a multi-threaded build tool would). Every derivation therefore runs on a single
//! long-lived worker thread, and callers on any thread wait for its answer.

use std::sync::mpsc::{self, Sender};
use std::sync::{Mutex, OnceLock};

type Job = Box<dyn FnOnce() + Send>;

static WORKER: OnceLock<Mutex<Sender<Job>>> = OnceLock::new();

/// Runs `f` on the Symbolica thread and returns its result, or `None` if that thread is gone
/// (it panicked on an earlier job: a generator bug).
pub fn on_symbolica_thread<R: Send + 'static>(f: impl FnOnce() -> R + Send + 'static) -> Option<R> {
    let sender = WORKER.get_or_init(|| {
        let (tx, rx) = mpsc::channel::<Job>();
        // If the thread cannot be spawned, `rx` is dropped with the closure: every send then
        // fails and callers get `None`.
        let _ = std::thread::Builder::new().name("symbolica".into()).spawn(move || {
            for job in rx {
                job();
            }
        });
        Mutex::new(tx)
    });
    let (tx, rx) = mpsc::sync_channel(1);
    let job: Job = Box::new(move || {
        let _ = tx.send(f());
    });
    sender.lock().ok()?.send(job).ok()?;
    rx.recv().ok()
}
