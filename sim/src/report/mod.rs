//! The results page: one self-contained `index.html` that replays each scenario's log in 3D
//! (the arm, the end-effector path against its reference, the wall and the contact force), with
//! a time slider, play/pause and speed, beside the run's numbers and the paper's, the PNG plots
//! and, when there is one, an identification's fit.
//!
//! The page embeds its data as JSON and three.js (vendored, `sim/assets/viewer/`) as text that
//! it imports from a `blob:` URL, so it opens from the file system, from a copied folder, with
//! no server and no network. All kinematics is done here: a [`Replay`] carries the joint frame
//! origins of every frame, so any table's robot replays.
//!
//! ```
//! use js10_sim::report::{Comparison, ComparisonRow, Page};
//! let mut page = Page::new("JS-10 results", "written by a doctest");
//! page.add_comparison(Comparison {
//!     title: "Table 4".into(),
//!     rows: vec![ComparisonRow { quantity: "e = 0".into(), value: "3.1e-4 m".into(), paper: "3.3e-4 m".into() }],
//!     note: String::new(),
//! });
//! let html = page.to_html().unwrap();
//! assert!(html.starts_with("<!DOCTYPE html>") && html.contains("3.3e-4 m"));
//! ```

mod html;
mod model;
mod replay;

pub use model::{Comparison, ComparisonRow, Identification, IdentifiedParameter, PageData, Plot, Point, Replay, WallGeometry};
pub use replay::{DECIMALS, MAX_FRAMES, ReplayError};

use std::path::Path;

/// The page being assembled; [`Page::write`] writes it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Page {
    data: PageData,
}

impl Page {
    pub fn new(title: &str, subtitle: &str) -> Self {
        Page { data: PageData { title: title.into(), subtitle: subtitle.into(), ..PageData::default() } }
    }

    pub fn add_replay(&mut self, replay: Replay) {
        self.data.replays.push(replay);
    }

    pub fn add_comparison(&mut self, comparison: Comparison) {
        self.data.comparisons.push(comparison);
    }

    /// Embeds a PNG (its bytes) under `title`, captioned with the `file` it was written to.
    pub fn add_plot(&mut self, title: &str, file: &str, png: &[u8]) {
        let src = format!("data:image/png;base64,{}", html::base64(png));
        self.data.plots.push(Plot { title: title.into(), file: file.into(), src });
    }

    /// Shows an identification's fit in its own section (none by default).
    pub fn set_identification(&mut self, identification: Identification) {
        self.data.identification = Some(identification);
    }

    pub fn data(&self) -> &PageData {
        &self.data
    }

    /// The whole page.
    pub fn to_html(&self) -> Result<String, serde_json::Error> {
        html::render(&self.data)
    }

    /// Writes the page to `path`.
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let text = self.to_html().map_err(|e| format!("cannot serialise the page's data: {e}"))?;
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}
