//! Build-script entry point, in the style of `prost-build`.
//!
//! ```no_run
//! // build.rs
//! fn main() {
//!     if let Err(e) = codegen::Builder::new().table("js10.toml").generate() {
//!         eprintln!("{e}");
//!         std::process::exit(1);
//!     }
//! }
//! // src/lib.rs: include!(concat!(env!("OUT_DIR"), "/js10.rs"));
//! ```

use crate::error::BuildError;
use crate::generate::{Options, Report, generate_with};
use crate::model::{LoadOptions, Purpose, Robot};
use std::path::{Path, PathBuf};

/// Configures and runs code generation for one or more tables.
#[derive(Clone, Debug)]
pub struct Builder {
    tables: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    cargo_metadata: bool,
    options: LoadOptions,
    generation: Options,
}

/// What one table produced.
#[derive(Clone, Debug)]
pub struct Output {
    /// The module name: the table's file stem as a Rust identifier (`puma560-akb` -> `puma560_akb`).
    pub module: String,
    pub code: PathBuf,
    pub report_path: PathBuf,
    pub report: Report,
}

/// The builder's error.
pub type Error = BuildError;

/// The module name of a table file (see [`crate::emit::ident::module`]).
pub fn module_name(path: &Path) -> String {
    crate::emit::ident::module(path)
}

impl Default for Builder {
    fn default() -> Self {
        Self::new()
    }
}

impl Builder {
    pub fn new() -> Self {
        Builder { tables: Vec::new(), out_dir: None, cargo_metadata: true, options: LoadOptions::default(), generation: Options::default() }
    }

    /// Adds a table (TOML).
    pub fn table(mut self, path: impl AsRef<Path>) -> Self {
        self.tables.push(path.as_ref().to_path_buf());
        self
    }

    /// Where the code and reports go; defaults to `OUT_DIR`.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:rerun-if-changed` for each table (default true).
    pub fn cargo_metadata(mut self, on: bool) -> Self {
        self.cargo_metadata = on;
        self
    }

    /// Strict mode (default false): a table's warnings are errors, so a build script fails on a
    /// snapped right angle or an implausible inertia instead of printing it.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/ur5.urdf");
    /// let dir = std::env::temp_dir().join(format!("builder-strict-doc-{}", std::process::id()));
    /// let e = codegen::Builder::new().table(path).out_dir(&dir).cargo_metadata(false).strict(true).generate().unwrap_err();
    /// assert!(e.to_string().contains("strict"), "{e}");
    /// # std::fs::remove_dir_all(&dir).ok();
    /// ```
    pub fn strict(mut self, on: bool) -> Self {
        self.options.strict = on;
        self
    }

    /// Significance pruning (default off): the terms of A, B, C and g whose largest magnitude
    /// over the joint-limit box is below `tolerance` times the largest term of their element
    /// are dropped, and the report's `pruning` gives each element's certified worst-case error
    /// (see [`crate::generate::prune`]). The fused functions (`dynamics`, `all`, ...) stay exact.
    /// A tolerance outside `[0, 1)`, or a prismatic joint without position limits, fails
    /// [`generate`](Self::generate).
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/puma560-akb.toml");
    /// let dir = std::env::temp_dir().join(format!("builder-prune-doc-{}", std::process::id()));
    /// let out = codegen::Builder::new().table(path).out_dir(&dir).cargo_metadata(false).prune(0.01).generate().unwrap();
    /// let pruning = out[0].report.pruning.as_ref().unwrap();
    /// assert!(pruning.dropped_terms > 0 && pruning.functions.iter().all(|f| f.max_error_bound.is_finite()));
    /// let e = codegen::Builder::new().table(path).out_dir(&dir).cargo_metadata(false).prune(1.5).generate().unwrap_err();
    /// assert!(e.to_string().contains("prune tolerance 1.5"), "{e}");
    /// # std::fs::remove_dir_all(&dir).ok();
    /// ```
    pub fn prune(mut self, tolerance: f64) -> Self {
        self.generation.prune = Some(tolerance);
        self
    }

    /// Run-time CPU dispatch (default off): every function of at least
    /// [`CPU_DISPATCH_MIN_OPERATIONS`](crate::generate::CPU_DISPATCH_MIN_OPERATIONS) operations
    /// is compiled twice, for the build's target and for x86-64 with AVX-512 (F, VL, DQ, BW),
    /// and each call runs the AVX-512 build where the CPU has it: its 32 vector registers spare
    /// the long functions their spills, so that a portable build (no `-C target-cpu`) runs them
    /// about as fast as a build for the CPU. The values are the same bit for bit (but for the
    /// derivatives, whose AVX-512 build is computed by lanes where that is shorter, eight
    /// directions per instruction, and agrees within rounding; see [`crate::graph::lanes`]); the module's
    /// `portable` submodule keeps the target's build callable, `runs_avx512()` says which one
    /// runs. The cost: the long functions compile twice, and the module holds `unsafe` blocks
    /// (the detection, and each call of an AVX-512 build after it; see [`crate::emit::dispatch`]),
    /// so that a crate including it needs `#![deny(unsafe_code)]` rather than `forbid`. Off, the
    /// module has no `unsafe`.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar-2r.toml");
    /// let dir = std::env::temp_dir().join(format!("builder-dispatch-doc-{}", std::process::id()));
    /// let out = codegen::Builder::new().table(path).out_dir(&dir).cargo_metadata(false).cpu_dispatch(true).generate().unwrap();
    /// let code = std::fs::read_to_string(&out[0].code).unwrap();
    /// assert!(code.contains("pub mod portable") && code.contains("pub fn runs_avx512()"));
    /// # std::fs::remove_dir_all(&dir).ok();
    /// ```
    pub fn cpu_dispatch(mut self, on: bool) -> Self {
        self.generation.cpu_dispatch = on.then_some(crate::generate::CPU_DISPATCH_MIN_OPERATIONS);
        self
    }

    /// Validates every table (and that the generator takes its joint count,
    /// [`MAX_JOINTS_GENERATED`](crate::model::MAX_JOINTS_GENERATED)), derives and emits `<module>.rs` and `<module>.report.json`.
    pub fn generate(self) -> Result<Vec<Output>, Error> {
        let out_dir = match self.out_dir.clone().or_else(|| std::env::var_os("OUT_DIR").map(PathBuf::from)) {
            Some(d) => d,
            None => return Err(Error::NoOutDir),
        };
        std::fs::create_dir_all(&out_dir).map_err(|source| Error::Io { path: out_dir.clone(), source })?;
        let mut outputs = Vec::new();
        for table in &self.tables {
            if self.cargo_metadata {
                println!("cargo:rerun-if-changed={}", table.display());
            }
            let loaded = Robot::from_path_with(table, &self.options)?;
            // Before any derivation: a robot too large is refused at once, not after hours.
            loaded.robot.check_size(Purpose::Generate).map_err(|e| e.with_path(table))?;
            if self.cargo_metadata {
                // A table's meshes are inputs too.
                for file in &loaded.sources {
                    println!("cargo:rerun-if-changed={}", file.display());
                }
            }
            let robot = loaded.robot;
            let source = table.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let generated =
                generate_with(&robot, &source, &self.generation).map_err(|source| Error::Generate { table: table.clone(), source })?;
            say_progress(table, &generated.report);
            let module = module_name(table);
            let code = out_dir.join(format!("{module}.rs"));
            let report_path = out_dir.join(format!("{module}.report.json"));
            write_if_changed(&code, generated.code.as_bytes())?;
            let json =
                serde_json::to_string_pretty(&generated.report).map_err(|e| Error::Io { path: report_path.clone(), source: e.into() })?;
            std::fs::write(&report_path, json).map_err(|source| Error::Io { path: report_path.clone(), source })?;
            outputs.push(Output { module, code, report_path, report: generated.report });
        }
        Ok(outputs)
    }
}

/// Leaves an identical file untouched so that its dependents are not rebuilt.
fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    if std::fs::read(path).ok().as_deref() == Some(bytes) {
        return Ok(());
    }
    std::fs::write(path, bytes).map_err(|source| Error::Io { path: path.to_path_buf(), source })
}

/// Generations this long are worth a line in the build output.
const NOTICEABLE_SECONDS: f64 = 3.0;

/// One line for a generation that took long enough to notice, or that gave up the symbolic
/// expansion (so that a slow or different build says why).
fn say_progress(table: &Path, report: &Report) {
    let seconds = report.generation_seconds;
    if seconds >= NOTICEABLE_SECONDS || report.akb != "derived" {
        let akb = if report.akb == "derived" {
            format!("symbolic derivation {:.2} s", report.derivation_seconds)
        } else {
            format!("AKB {}", report.akb)
        };
        crate::symbolic::worker::say(&format!("{}: {} joints generated in {seconds:.2} s ({akb})", table.display(), report.dof));
    }
}
