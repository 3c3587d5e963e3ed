//! Why code was not generated: the generator's one error type, and the build script's.

use crate::model::{TableError, ValidationErrors};
use std::path::PathBuf;

pub use crate::symbolic::worker::WorkerError;

/// Why [`generate`](crate::generate::generate) produced no code.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The robot breaks a table rule (only for robots built in code: tables are validated when read).
    #[error("invalid robot:\n{0}")]
    Invalid(ValidationErrors),
    /// More joints than the generator takes ([`MAX_JOINTS_GENERATED`](crate::model::MAX_JOINTS_GENERATED)).
    #[error("{0}")]
    TooLarge(TableError),
    /// The emitted tokens did not parse as Rust: a generator bug.
    #[error("internal error: the emitted code is not valid Rust: {0}")]
    Emit(#[from] syn::Error),
    /// The Symbolica worker could not run the job (lock file, thread).
    #[error(transparent)]
    Worker(#[from] WorkerError),
    /// A derivation asked to run without a budget did not finish within one (not reached).
    /// The derivation's A(q) is too large for its Christoffel symbols to be derived.
    #[error("{0}")]
    Budget(String),
    /// The model cannot be pruned as asked (see [`crate::generate::prune`]).
    #[error("{0}")]
    Prune(#[from] crate::generate::prune::PruneError),
}

/// Why [`Builder::generate`](crate::Builder::generate) failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("{0}")]
    Table(#[from] TableError),
    /// Neither `out_dir` nor the `OUT_DIR` environment variable (set by cargo for build scripts).
    #[error("no output directory: call Builder::out_dir or run from a build script (OUT_DIR)")]
    NoOutDir,
    #[error("cannot write {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// Generation failed after the table was read.
    #[error("{}: {source}", table.display())]
    Generate { table: PathBuf, source: GenerateError },
}
