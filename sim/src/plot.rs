//! PNG line charts (stacked panels) and grouped bar charts, drawn with `plotters`.
//!
//! Text uses DejaVu Sans embedded with `include_bytes!` and registered with plotters' `ab_glyph`
//! font backend, so rendering does not depend on system fonts or fontconfig (fresh CI machines).
//! Glyphs are placed by a thin backend wrapper (`Canvas`) because plotters 0.3.7's own ab_glyph
//! text path drops each glyph's left side bearing, giving visibly uneven letter spacing.
//!
//! PNG encoding uses `png` directly instead of plotters' `bitmap_encoder` feature, which pulls in
//! the whole `image` crate (more than half of the build time on 2 cores).
//!
//! Behind the crate's `plot` feature (which the `js10` CLI enables), so that simulations without
//! plots do not compile plotters. The font and its license are in `assets/`.
//!
//! Policies, chosen so that a broken run is loud rather than a plausible-looking wrong picture:
//! - NaN/infinite values are an error naming the chart and series (never dropped);
//! - on a log axis every value (points, reference lines, bars) must be > 0, else an error;
//! - a chart with no data at all still renders (default range, "no data" note), so an empty
//!   result stays visible in the report instead of aborting the whole figure;
//! - all input is checked before drawing, and the file is only written once the image is complete;
//! - sizes are validated, so plotters never sees an area too small for its axes.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, ScaleFont, point};
use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{AsRangedCoord, DefaultFormatting, KeyPointHint, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::{CoordTranslate, Shift};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind};

/// Embedded so text renders without any system font (DejaVu license: assets/DejaVuSans-LICENSE.txt).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Below these, axes and labels no longer fit (and plotters could get negative areas).
pub const MIN_WIDTH: u32 = 300;
/// Minimum height of one panel (or of a bar chart), see [`MIN_WIDTH`].
pub const MIN_PANEL_HEIGHT: u32 = 150;
/// Largest accepted image side, to catch unit mix-ups before allocating a huge buffer.
pub const MAX_SIDE: u32 = 16_384;
/// Largest accepted pixel count (the RGB buffer is 3 bytes per pixel).
pub const MAX_PIXELS: u64 = 40_000_000;

/// One line of a chart. An empty `label` keeps the line out of the legend.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { label: label.into(), points }
    }
}

/// A horizontal reference line (e.g. a force limit), drawn dashed, with a legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub label: String,
    pub y: f64,
}

/// One panel. References and markers are always inside the automatic ranges, so a limit or an
/// impact time is visible even when the data never reaches it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub references: Vec<Reference>,
    /// Vertical dashed lines `(label, x)`, e.g. the impact time; the label is written at the top.
    pub markers: Vec<(String, f64)>,
    pub log_y: bool,
}

impl Chart {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Self::default() }
    }
}

/// Grouped bars for a small table: one slot per category, one bar per group inside it.
/// `None` marks a missing value (drawn as "n/a"); every group needs one entry per category.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarChart {
    pub title: String,
    pub y_label: String,
    pub categories: Vec<String>,
    pub groups: Vec<(String, Vec<Option<f64>>)>,
    pub log_y: bool,
}

/// Why a plot could not be written; `Display` gives `cannot write <path>: <reason>`.
#[derive(Debug)]
pub struct PlotError {
    pub path: PathBuf,
    pub kind: PlotErrorKind,
}

/// The reason inside a [`PlotError`]. Chart names are titles, or `#n` (1-based) when untitled.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotErrorKind {
    /// `write_png` got an empty chart list.
    NoCharts,
    /// Requested image size outside `MIN_*` / `MAX_*` (height is the total image height).
    BadSize { width: u32, height: u64 },
    /// Only `*.png` file names are accepted, so a file's name matches its content.
    NotPng,
    /// A NaN or infinite value. `item` is e.g. `series "force"`, `at` e.g. `point 3 (x = 0.1, y = NaN)`.
    NonFinite { chart: String, item: String, at: String },
    /// A value <= 0 on a log-scale axis.
    NonPositiveOnLog { chart: String, item: String, at: String, value: f64 },
    /// A bar chart without categories or groups, or a group with the wrong number of values.
    BadBarChart { chart: String, detail: String },
    /// The values cannot be given an axis range in f64 (e.g. spanning beyond f64::MAX).
    RangeUnrepresentable { chart: String },
    /// The embedded font did not parse (corrupt asset).
    Font,
    /// Creating the output file failed.
    Io(std::io::Error),
    /// plotters reported a drawing or PNG-encoding failure.
    Render(String),
}

impl fmt::Display for PlotErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoCharts => write!(f, "no charts to draw (empty chart list)"),
            Self::BadSize { width, height } => write!(
                f,
                "image size {width}x{height} px is not supported (width {MIN_WIDTH}..={MAX_SIDE}, panel height >= {MIN_PANEL_HEIGHT}, \
                 height <= {MAX_SIDE}, at most {MAX_PIXELS} pixels)"
            ),
            Self::NotPng => write!(f, "the file name must end in .png"),
            Self::NonFinite { chart, item, at } => write!(f, "{item} in chart \"{chart}\" has a non-finite value at {at}"),
            Self::NonPositiveOnLog { chart, item, at, value } => {
                write!(f, "{item} in chart \"{chart}\" has {value} at {at}, but its log-scale y axis needs values > 0")
            }
            Self::BadBarChart { chart, detail } => write!(f, "bar chart \"{chart}\" {detail}"),
            Self::RangeUnrepresentable { chart } => {
                write!(f, "the values of chart \"{chart}\" span a range that cannot be represented on an axis")
            }
            Self::Font => write!(f, "the embedded font could not be loaded"),
            Self::Io(e) => write!(f, "{e}"),
            Self::Render(e) => write!(f, "drawing failed: {e}"),
        }
    }
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.kind)
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            PlotErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}

/// Writes the charts stacked vertically into one PNG of exactly `width` x `charts.len() * panel_height`
/// pixels; a non-empty `title` takes a band off the top, the panels share the rest equally.
/// All panels get the same y-label column so their x axes line up.
pub fn write_png(path: &Path, title: &str, charts: &[Chart], width: u32, panel_height: u32) -> Result<(), PlotError> {
    write_png_inner(path, title, charts, width, panel_height).map_err(|kind| PlotError { path: path.to_path_buf(), kind })
}

/// Writes one grouped bar chart of exactly `width` x `height` pixels.
pub fn write_bar_png(path: &Path, chart: &BarChart, width: u32, height: u32) -> Result<(), PlotError> {
    write_bar_inner(path, chart, width, height).map_err(|kind| PlotError { path: path.to_path_buf(), kind })
}

type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// Tableau-10: distinct, colour-blind friendlier than plotters' primaries.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
/// Palette colour `i`; every second round of ten is darkened so up to 20 lines stay distinguishable.
fn palette(i: usize) -> RGBColor {
    let RGBColor(r, g, b) = PALETTE[i % PALETTE.len()];
    let dark = |c: u8| (f64::from(c) * 0.55) as u8;
    if (i / PALETTE.len()) % 2 == 1 { RGBColor(dark(r), dark(g), dark(b)) } else { RGBColor(r, g, b) }
}

const MARKER_COLOR: RGBColor = RGBColor(70, 70, 70);
const NOTE_COLOR: RGBColor = RGBColor(120, 120, 120);

/// Sizes are designed for 1200 px wide, >= 300 px tall panels; smaller panels shrink text gently
/// (square root) so axes keep room for data, larger ones grow it.
struct Look {
    scale: f64,
}

impl Look {
    fn new(width: u32, panel_height: u32) -> Self {
        let s = (f64::from(width) / 1200.0).sqrt().min((f64::from(panel_height) / 300.0).sqrt());
        Self { scale: s.clamp(0.6, 2.0) }
    }
    fn px(&self, v: f64) -> u32 {
        (v * self.scale).round() as u32
    }
    fn font(&self, size: f64) -> FontDesc<'static> {
        FontDesc::new(FontFamily::SansSerif, size * self.scale, FontStyle::Normal)
    }
    fn font_px(&self, size: f64) -> f64 {
        size * self.scale
    }
    fn line(&self) -> u32 {
        self.px(2.0).max(1)
    }
    const TITLE: f64 = 30.0;
    const CAPTION: f64 = 24.0;
    const DESC: f64 = 20.0;
    const TICK: f64 = 17.0;
    const NOTE: f64 = 15.0;
}

fn write_png_inner(path: &Path, title: &str, charts: &[Chart], width: u32, panel_height: u32) -> Result<(), PlotErrorKind> {
    if charts.is_empty() {
        return Err(PlotErrorKind::NoCharts);
    }
    let height = u64::from(panel_height) * charts.len() as u64;
    check_size(width, panel_height, height)?;
    check_png_name(path)?;
    let prepared = charts.iter().enumerate().map(|(i, c)| prepare_chart(i, c)).collect::<Result<Vec<_>, _>>()?;
    let look = Look::new(width, panel_height);
    let title_band = if title.is_empty() { 0 } else { look.px(Look::TITLE / 1.24) + 10 };
    let panel_h = (height as u32 - title_band) / charts.len() as u32;
    // Tick counts from the space available, so small panels do not get overlapping labels.
    let labels = Labels {
        x: label_budget(f64::from(width) * 0.85, look.font_px(Look::TICK) * 7.0),
        y: label_budget(plot_height(&look, panel_h, true, true), look.font_px(Look::TICK) * 2.2),
    };
    render(path, (width, height as u32), |root| {
        let body = if title.is_empty() { root.clone() } else { root.titled(title, look.font(Look::TITLE)).map_err(draw_err)? };
        let y_area = prepared
            .iter()
            .zip(charts)
            .map(|(p, c)| y_label_area(root, &look, &y_tick_labels(&p.y, p.log, labels.y), !c.y_label.is_empty()))
            .try_fold(0, |acc, w| w.map(|w| acc.max(w)))?;
        for ((area, chart), p) in body.split_evenly((charts.len(), 1)).iter().zip(charts).zip(&prepared) {
            if p.log {
                let r = p.y.clone();
                draw_line_panel(area, chart, p, &look, y_area, labels, LogAxis::new(&p.y), move |v| fmt_log(v, &r))?;
            } else {
                let r = p.y.clone();
                draw_line_panel(area, chart, p, &look, y_area, labels, p.y.clone(), move |v| fmt_linear(v, &r))?;
            }
        }
        Ok(())
    })
}

/// Checked ranges for one line chart.
struct Prepared {
    x: Range<f64>,
    y: Range<f64>,
    log: bool,
    has_data: bool,
}

/// Min/max accumulator; `None` until a value arrives.
#[derive(Default, Clone, Copy)]
struct Extent(Option<(f64, f64)>);

impl Extent {
    fn add(&mut self, v: f64) {
        self.0 = Some(match self.0 {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
}

fn chart_name(index: usize, title: &str) -> String {
    if title.is_empty() { format!("#{}", index + 1) } else { title.to_string() }
}

fn item_name(kind: &str, index: usize, label: &str) -> String {
    if label.is_empty() { format!("{kind} #{}", index + 1) } else { format!("{kind} \"{label}\"") }
}

fn prepare_chart(index: usize, c: &Chart) -> Result<Prepared, PlotErrorKind> {
    let chart = chart_name(index, &c.title);
    let (mut xs, mut ys) = (Extent::default(), Extent::default());
    let mut has_data = false;
    let non_finite = |item: String, at: String| PlotErrorKind::NonFinite { chart: chart.clone(), item, at };
    let non_positive = |item: String, at: String, value| PlotErrorKind::NonPositiveOnLog { chart: chart.clone(), item, at, value };
    for (si, s) in c.series.iter().enumerate() {
        for (pi, &(x, y)) in s.points.iter().enumerate() {
            if !x.is_finite() || !y.is_finite() {
                return Err(non_finite(item_name("series", si, &s.label), format!("point {pi} (x = {x}, y = {y})")));
            }
            if c.log_y && y <= 0.0 {
                return Err(non_positive(item_name("series", si, &s.label), format!("point {pi}"), y));
            }
            xs.add(x);
            ys.add(y);
            has_data = true;
        }
    }
    for (ri, r) in c.references.iter().enumerate() {
        if !r.y.is_finite() {
            return Err(non_finite(item_name("reference line", ri, &r.label), format!("y = {}", r.y)));
        }
        if c.log_y && r.y <= 0.0 {
            return Err(non_positive(item_name("reference line", ri, &r.label), "y".into(), r.y));
        }
        ys.add(r.y);
    }
    for (mi, (label, x)) in c.markers.iter().enumerate() {
        if !x.is_finite() {
            return Err(non_finite(item_name("marker", mi, label), format!("x = {x}")));
        }
        xs.add(*x);
    }
    let unrepresentable = || PlotErrorKind::RangeUnrepresentable { chart: chart.clone() };
    let x = match xs.0 {
        None => 0.0..1.0,
        Some((lo, hi)) => pad_linear(lo, hi).ok_or_else(unrepresentable)?,
    };
    let y = match (ys.0, c.log_y) {
        (None, false) => 0.0..1.0,
        (None, true) => 1.0..10.0,
        (Some((lo, hi)), false) => pad_linear(lo, hi).ok_or_else(unrepresentable)?,
        (Some((lo, hi)), true) => pad_log(lo, hi, 0.0).ok_or_else(unrepresentable)?,
    };
    Ok(Prepared { x, y, log: c.log_y, has_data })
}

/// 5 % padding; a (near) zero span is widened around its value because plotters divides by the span.
fn pad_linear(lo: f64, hi: f64) -> Option<Range<f64>> {
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    let (a, b) = if span > mag * 1e-9 && span > 1e-200 {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let mid = lo + span / 2.0;
        let half = if mag >= 1e-200 { mag * 0.05 } else { 1.0 };
        (mid - half, mid + half)
    };
    (a.is_finite() && b.is_finite() && b > a).then_some(a..b)
}

/// Padding in decades. The range always contains a power of ten, so the axis has at least one "1eN" label.
/// `top_frac` > 0 reserves that fraction of the axis above the data (room for a legend).
fn pad_log(lo: f64, hi: f64, top_frac: f64) -> Option<Range<f64>> {
    let (l, h) = (lo.log10(), hi.log10());
    let pad = ((h - l) * 0.05).max(0.1);
    let mut a = l - pad;
    if a.ceil() > (h + pad).floor() {
        a = a.floor();
    }
    let b = ((h - top_frac * a) / (1.0 - top_frac)).max(h + pad);
    let (a, b) = (10f64.powf(a), 10f64.powf(b));
    (a > 0.0 && b.is_finite() && b > a).then_some(a..b)
}

/// Linear bar axis: starts at 0 (bars grow from 0) and reserves `top_frac` of the height above the tallest bar.
fn pad_bars_linear(lo: f64, hi: f64, top_frac: f64) -> Option<Range<f64>> {
    let (lo, hi) = (lo.min(0.0), hi.max(0.0));
    let hi = if hi - lo > 0.0 { hi } else { 1.0 };
    let a = if lo < 0.0 { lo - 0.12 * (hi - lo) } else { 0.0 };
    let b = (hi - top_frac * a) / (1.0 - top_frac);
    (a.is_finite() && b.is_finite() && b > a).then_some(a..b)
}

fn check_size(width: u32, panel_height: u32, height: u64) -> Result<(), PlotErrorKind> {
    let ok = (MIN_WIDTH..=MAX_SIDE).contains(&width)
        && panel_height >= MIN_PANEL_HEIGHT
        && height <= u64::from(MAX_SIDE)
        && u64::from(width) * height <= MAX_PIXELS;
    if ok { Ok(()) } else { Err(PlotErrorKind::BadSize { width, height }) }
}

fn check_png_name(path: &Path) -> Result<(), PlotErrorKind> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(()),
        _ => Err(PlotErrorKind::NotPng),
    }
}

/// Parses the embedded font once, and registers it with plotters, whose `ab_glyph` backend only knows
/// registered fonts (it still measures text for layout).
fn font() -> Result<&'static FontRef<'static>, PlotErrorKind> {
    static PARSED: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    PARSED
        .get_or_init(|| {
            let parsed = FontRef::try_from_slice(FONT).ok()?;
            register_font("sans-serif", FontStyle::Normal, FONT).ok()?;
            Some(parsed)
        })
        .as_ref()
        .ok_or(PlotErrorKind::Font)
}

fn draw_err(e: impl fmt::Display) -> PlotErrorKind {
    PlotErrorKind::Render(e.to_string())
}

/// Draws into memory and encodes with `png` directly: plotters' file output (`bitmap_encoder`) pulls in the
/// `image` crate, over half the build time, and reports io errors only as Debug text. The file is written
/// in one go at the end, so a failed render never leaves a half-drawn PNG.
fn render(path: &Path, size: (u32, u32), draw: impl FnOnce(&Area) -> Result<(), PlotErrorKind>) -> Result<(), PlotErrorKind> {
    let font = font()?;
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let inner = BitMapBackend::with_buffer_and_format(&mut pixels, size).map_err(draw_err)?;
        let root = Canvas { inner, font }.into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(draw_err)?;
    writer.write_image_data(&pixels).map_err(draw_err)?;
    writer.finish().map_err(draw_err)?;
    std::fs::write(path, &bytes).map_err(|e| {
        let _ = std::fs::remove_file(path);
        PlotErrorKind::Io(e)
    })
}

/// `BitMapBackend` with its own text rendering; all other drawing is delegated unchanged.
/// plotters 0.3.7 draws ab_glyph glyphs at their ink box instead of pen position + side bearing
/// ("limit 1 0 N"), and puts the baseline above its own layout box (titles touch the image edge).
struct Canvas<'a> {
    inner: BitMapBackend<'a>,
    font: &'static FontRef<'static>,
}

type BackendResult<'a> = Result<(), DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>>;

// Boilerplate: every method but `draw_text` forwards to the bitmap backend one by one, since the
// trait's default methods would draw through `draw_pixel` instead of its own routines.
impl<'a> DrawingBackend for Canvas<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> BackendResult<'a> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> BackendResult<'a> {
        self.inner.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> BackendResult<'a> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, style: &S) -> BackendResult<'a> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> BackendResult<'a> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> BackendResult<'a> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> BackendResult<'a> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> BackendResult<'a> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> BackendResult<'a> {
        self.inner.blit_bitmap(pos, size, src)
    }

    /// Same anchoring as plotters' default (its layout box, which also sized the label areas),
    /// but glyphs at pen position + kerning, with capitals centred vertically in the box.
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> BackendResult<'a> {
        let color = style.color();
        if color.alpha <= 0.0 {
            return Ok(());
        }
        let ((min_x, min_y), (max_x, max_y)) = style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (w, h) = (max_x - min_x, max_y - min_y);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let font = self.font.as_scaled(style.size() as f32);
        let cap = font.outline_glyph(font.scaled_glyph('H')).map_or(font.ascent() * 0.8, |g| -g.px_bounds().min.y);
        let baseline = (h as f32 + cap) / 2.0;
        let mut coverage = Vec::new();
        let (mut pen, mut prev) = (0.0f32, None);
        for ch in text.chars() {
            let id = font.glyph_id(ch);
            if let Some(prev) = prev {
                pen += font.kern(prev, id);
            }
            prev = Some(id);
            if let Some(glyph) = font.outline_glyph(id.with_scale_and_position(font.scale(), point(pen, baseline))) {
                let b = glyph.px_bounds();
                glyph.draw(|gx, gy, c| coverage.push((b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32, c)));
            }
            pen += font.h_advance(id);
        }
        let transform = style.transform();
        for (x, y, c) in coverage {
            if c > 0.0 {
                let (x, y) = transform.transform(x + dx - min_x, y + dy - min_y);
                let color = BackendColor { alpha: color.alpha * f64::from(c.min(1.0)), rgb: color.rgb };
                self.inner.draw_pixel((pos.0 + x, pos.1 + y), color)?;
            }
        }
        Ok(())
    }
}

/// Tick labels as the mesh will draw them, to size the y-label column before drawing.
fn y_tick_labels(y: &Range<f64>, log: bool, max: usize) -> Vec<String> {
    if log {
        log_ticks(y, max, false).into_iter().map(|v| fmt_log(v, y)).collect()
    } else {
        RangedCoordf64::from(y.clone()).key_points(max).into_iter().map(|v| fmt_linear(v, y)).collect()
    }
}

/// Maximum tick-label counts for the x and y axes of a panel.
#[derive(Clone, Copy)]
struct Labels {
    x: usize,
    y: usize,
}

fn label_budget(len_px: f64, px_per_label: f64) -> usize {
    (len_px / px_per_label).floor().clamp(2.0, 12.0) as usize
}

/// Rough plot-area height of a panel, for tick budgets and bar headroom (exact layout is plotters').
fn plot_height(look: &Look, area_h: u32, has_title: bool, has_x_desc: bool) -> f64 {
    let caption = if has_title { look.px(Look::CAPTION * 1.6) } else { 0 };
    f64::from(area_h.saturating_sub(caption + x_label_area(look, has_x_desc) + look.px(20.0)).max(1))
}

/// Log axis choosing its own ticks: plotters' `LogCoord` can emit one tick twice (drawn bold) and puts
/// ~100 light lines into a decade. Labels: all of 1..9 x 10^k, or 1/2/5, or (every n-th) power of ten,
/// whichever is densest while keeping labels about one slot apart.
struct LogAxis {
    inner: LogCoord<f64>,
    range: Range<f64>,
}

impl LogAxis {
    fn new(range: &Range<f64>) -> Self {
        Self { inner: (range.start..range.end).log_scale().into(), range: range.clone() }
    }
}

impl Ranged for LogAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        log_ticks(&self.range, hint.max_num_points(), hint.weight().allow_light_points())
    }
    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

fn log_ticks(r: &Range<f64>, max_labels: usize, light: bool) -> Vec<f64> {
    let (lo, hi) = (r.start, r.end);
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let decades = (hi / lo).log10();
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let pick = |mults: &[u32], stride: i32| -> Vec<f64> {
        (k0..=k1)
            .filter(|k| k.rem_euclid(stride) == 0)
            .flat_map(|k| mults.iter().map(move |&m| if k >= 0 { f64::from(m) * 10f64.powi(k) } else { f64::from(m) / 10f64.powi(-k) }))
            .filter(|&v| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9))
            .collect()
    };
    const ALL: [u32; 9] = [1, 2, 3, 4, 5, 6, 7, 8, 9];
    if light {
        return if decades <= 4.0 { pick(&ALL, 1) } else { pick(&[1], 1) };
    }
    // Smallest gap (in decades) each set has: log10(10/9) for 1..9, log10(2) for 1/2/5.
    let gap = decades / max_labels.max(1) as f64;
    let ticks = if gap <= (10f64 / 9.0).log10() {
        pick(&ALL, 1)
    } else if gap <= 2f64.log10() {
        pick(&[1, 2, 5], 1)
    } else {
        pick(&[1], gap.ceil() as i32)
    };
    if ticks.is_empty() { pick(&[1], 1) } else { ticks }
}

fn y_label_area(root: &Area, look: &Look, labels: &[String], has_desc: bool) -> Result<u32, PlotErrorKind> {
    let widest = widest_text(root, labels, &look.font(Look::TICK).into())?;
    let desc = if has_desc { look.px(Look::DESC * 1.6) } else { 0 };
    Ok(widest + look.px(16.0) + desc)
}

/// The width (px) of the widest of `texts` as plotters lays them out in `style`.
fn widest_text<S: AsRef<str>>(area: &Area, texts: impl IntoIterator<Item = S>, style: &TextStyle) -> Result<u32, PlotErrorKind> {
    texts.into_iter().try_fold(0, |widest, text| Ok(widest.max(area.estimate_text_size(text.as_ref(), style).map_err(draw_err)?.0)))
}

fn x_label_area(look: &Look, has_desc: bool) -> u32 {
    look.px(Look::TICK + 14.0) + if has_desc { look.px(Look::DESC * 1.3) } else { 0 }
}

/// The margins, label areas and title that line and bar panels share.
fn panel_builder<'a, 'c>(
    area: &'a Area<'c>,
    look: &Look,
    title: &str,
    has_x_desc: bool,
    y_area: u32,
) -> ChartBuilder<'a, 'static, Canvas<'c>> {
    let mut builder = ChartBuilder::on(area);
    builder.margin(look.px(10.0)).margin_right(look.px(30.0)).x_label_area_size(x_label_area(look, has_x_desc)).y_label_area_size(y_area);
    if !title.is_empty() {
        builder.caption(title, look.font(Look::CAPTION));
    }
    builder
}

/// The grid, tick labels and fonts that line and bar panels share.
fn style_mesh<'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &mut MeshStyle<'_, 'b, X, Y, DB>,
    look: &Look,
    labels: Labels,
    fx: &'b dyn Fn(&X::ValueType) -> String,
    fy: &'b dyn Fn(&Y::ValueType) -> String,
) {
    mesh.x_labels(labels.x)
        .y_labels(labels.y)
        .max_light_lines(5)
        .x_label_formatter(fx)
        .y_label_formatter(fy)
        .label_style(look.font(Look::TICK))
        .axis_desc_style(look.font(Look::DESC))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8));
}

#[allow(clippy::too_many_arguments)]
fn draw_line_panel<Y>(
    area: &Area,
    c: &Chart,
    p: &Prepared,
    look: &Look,
    y_area: u32,
    labels: Labels,
    y_spec: Y,
    fmt_y: impl Fn(f64) -> String,
) -> Result<(), PlotErrorKind>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut cc =
        panel_builder(area, look, &c.title, !c.x_label.is_empty(), y_area).build_cartesian_2d(p.x.clone(), y_spec).map_err(draw_err)?;

    let fx = |v: &f64| fmt_linear(*v, &p.x);
    let fy = |v: &f64| fmt_y(*v);
    let mut mesh = cc.configure_mesh();
    style_mesh(&mut mesh, look, labels, &fx, &fy);
    if !c.x_label.is_empty() {
        mesh.x_desc(&c.x_label);
    }
    if !c.y_label.is_empty() {
        mesh.y_desc(&c.y_label);
    }
    mesh.draw().map_err(draw_err)?;

    let (y_lo, y_hi) = (p.y.start, p.y.end);
    let legend_w = 20;
    for (i, s) in c.series.iter().enumerate() {
        let color = palette(i);
        let style = color.stroke_width(look.line());
        let anno = cc.draw_series(LineSeries::new(s.points.iter().copied(), style)).map_err(draw_err)?;
        if !s.label.is_empty() {
            anno.label(&s.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + legend_w, y)], style));
        }
        if s.points.len() == 1 {
            // A one-point line is invisible; show the point.
            cc.draw_series(s.points.iter().map(|&pt| Circle::new(pt, look.px(4.0), color.filled()))).map_err(draw_err)?;
        }
    }
    for (j, r) in c.references.iter().enumerate() {
        let style = palette(c.series.len() + j).stroke_width(look.line());
        let dash = (look.px(10.0) as i32, look.px(6.0) as i32);
        let anno =
            cc.draw_series(DashedLineSeries::new(vec![(p.x.start, r.y), (p.x.end, r.y)], dash.0, dash.1, style)).map_err(draw_err)?;
        if !r.label.is_empty() {
            anno.label(&r.label).legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + legend_w, y)], 6, 4, style));
        }
    }
    let x_span = p.x.end - p.x.start;
    let legend_labels: Vec<&str> =
        c.series.iter().map(|s| s.label.as_str()).chain(c.references.iter().map(|r| r.label.as_str())).filter(|l| !l.is_empty()).collect();
    let legend = legend_box(area, look, cc.plotting_area().dim_in_pixel().0, &legend_labels)?;
    let base = cc.plotting_area().get_base_pixel();
    let note: TextStyle = look.font(Look::NOTE).into();
    let mut next_dy = 6;
    for (label, x) in &c.markers {
        let style = MARKER_COLOR.stroke_width(look.line());
        cc.draw_series(DashedLineSeries::new(vec![(*x, y_lo), (*x, y_hi)], look.px(8.0) as i32, look.px(5.0) as i32, style))
            .map_err(draw_err)?;
        if !label.is_empty() {
            // Near the right edge the label goes left of the line to stay inside the plot; labels are stacked so
            // close markers do not overprint, and moved below the legend if they would hide under it.
            let right = *x > p.x.start + 0.75 * x_span;
            let (tw, th) = area.estimate_text_size(label, &note).map_err(draw_err)?;
            let (tw, th) = (tw as i32, th as i32);
            let mx = cc.backend_coord(&(*x, y_hi)).0 - base.0;
            let (left, dx) = if right { (mx - 6 - tw, -6) } else { (mx + 6, 6) };
            let mut dy = next_dy;
            if let Some((lx0, ly0, lx1, ly1)) = legend
                && left < lx1
                && left + tw > lx0
                && dy < ly1
                && dy + th > ly0
            {
                dy = ly1 + 6;
            }
            let pos = Pos::new(if right { HPos::Right } else { HPos::Left }, VPos::Top);
            let text = Text::new(label.clone(), (dx, dy), look.font(Look::NOTE).color(&MARKER_COLOR).pos(pos));
            cc.draw_series(std::iter::once(EmptyElement::at((*x, y_hi)) + text)).map_err(draw_err)?;
            next_dy = dy + th + look.px(6.0) as i32;
        }
    }
    if !p.has_data {
        let mid_y = if p.log { (y_lo * y_hi).sqrt() } else { (y_lo + y_hi) / 2.0 };
        let style = look.font(Look::CAPTION).color(&NOTE_COLOR).pos(Pos::new(HPos::Center, VPos::Center));
        cc.draw_series(std::iter::once(Text::new("no data", (p.x.start + x_span / 2.0, mid_y), style))).map_err(draw_err)?;
    }
    if !legend_labels.is_empty() {
        draw_legend(&mut cc, look)?;
    }
    Ok(())
}

const LEGEND_MARGIN: f64 = 10.0;
const LEGEND_GLYPH: f64 = 30.0;

fn draw_legend<'a, CT: CoordTranslate>(cc: &mut ChartContext<'a, Canvas<'a>, CT>, look: &Look) -> Result<(), PlotErrorKind> {
    cc.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(look.px(LEGEND_MARGIN))
        .legend_area_size(look.px(LEGEND_GLYPH))
        .background_style(WHITE)
        .border_style(BLACK.mix(0.4))
        .label_font(look.font(Look::TICK))
        .draw()
        .map_err(draw_err)
}

/// Where plotters will put the legend, `(x0, y0, x1, y1)` relative to the plotting area (mirrors
/// `SeriesLabelStyle::draw`: 1.25 line height, 5 px from the corner).
fn legend_box(area: &Area, look: &Look, plot_w: u32, labels: &[&str]) -> Result<Option<(i32, i32, i32, i32)>, PlotErrorKind> {
    if labels.is_empty() {
        return Ok(None);
    }
    let widest = widest_text(area, labels, &look.font(Look::TICK).into())?;
    let size = look.font_px(Look::TICK);
    let margin = look.px(LEGEND_MARGIN) as i32;
    let w = widest as i32 + look.px(LEGEND_GLYPH) as i32 + 2 * margin;
    let h = ((labels.len() - 1) as f64 * size * 1.25 + size / 1.24) as i32 + 2 * margin;
    let x0 = plot_w as i32 - w - 5;
    Ok(Some((x0, 5, x0 + w, 5 + h)))
}

fn write_bar_inner(path: &Path, c: &BarChart, width: u32, height: u32) -> Result<(), PlotErrorKind> {
    check_size(width, height, u64::from(height))?;
    check_png_name(path)?;
    let look = Look::new(width, height);
    let chart = chart_name(0, &c.title);
    let bad = |detail: String| PlotErrorKind::BadBarChart { chart: chart.clone(), detail };
    if c.categories.is_empty() {
        return Err(bad("has no categories".into()));
    }
    if c.groups.is_empty() {
        return Err(bad("has no groups".into()));
    }
    let mut ys = Extent::default();
    for (gi, (name, values)) in c.groups.iter().enumerate() {
        if values.len() != c.categories.len() {
            return Err(bad(format!("{} has {} values for {} categories", item_name("group", gi, name), values.len(), c.categories.len())));
        }
        for (ci, v) in values.iter().enumerate() {
            let Some(v) = *v else { continue };
            let at = || format!("{} (index {ci})", item_name("category", ci, &c.categories[ci]));
            if !v.is_finite() {
                return Err(PlotErrorKind::NonFinite { chart: chart.clone(), item: item_name("group", gi, name), at: at() });
            }
            if c.log_y && v <= 0.0 {
                return Err(PlotErrorKind::NonPositiveOnLog {
                    chart: chart.clone(),
                    item: item_name("group", gi, name),
                    at: at(),
                    value: v,
                });
            }
            ys.add(v);
        }
    }
    // Keep the legend (upper right) and value labels clear of the bars: reserve their height above the tallest bar.
    let plot_h = plot_height(&look, height, !c.title.is_empty(), false);
    let y_labels = label_budget(plot_h, look.font_px(Look::TICK) * 2.2);
    let legend_h = c.groups.len() as f64 * look.px(Look::TICK * 1.5) as f64 + look.px(40.0) as f64;
    let top_frac = ((legend_h + look.px(Look::NOTE * 2.0) as f64) / plot_h).clamp(0.1, 0.6);
    let y = match (ys.0, c.log_y) {
        (None, false) => 0.0..1.0,
        (None, true) => 1.0..10.0,
        (Some((lo, hi)), false) => {
            pad_bars_linear(lo, hi, top_frac).ok_or_else(|| PlotErrorKind::RangeUnrepresentable { chart: chart.clone() })?
        }
        (Some((lo, hi)), true) => pad_log(lo, hi, top_frac).ok_or_else(|| PlotErrorKind::RangeUnrepresentable { chart: chart.clone() })?,
    };
    render(path, (width, height), |root| {
        let y_area = y_label_area(root, &look, &y_tick_labels(&y, c.log_y, y_labels), !c.y_label.is_empty())?;
        let labels = Labels { x: c.categories.len(), y: y_labels };
        if c.log_y {
            let r = y.clone();
            draw_bars(root, c, &look, y_area, labels, &y, LogAxis::new(&y), move |v| fmt_log(v, &r), ys.0.is_some())
        } else {
            let r = y.clone();
            draw_bars(root, c, &look, y_area, labels, &y, y.clone(), move |v| fmt_linear(v, &r), ys.0.is_some())
        }
    })
}

#[allow(clippy::too_many_arguments)]
fn draw_bars<Y>(
    area: &Area,
    c: &BarChart,
    look: &Look,
    y_area: u32,
    labels: Labels,
    y: &Range<f64>,
    y_spec: Y,
    fmt_y: impl Fn(f64) -> String,
    has_data: bool,
) -> Result<(), PlotErrorKind>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let n = c.categories.len();
    let mut cc = panel_builder(area, look, &c.title, false, y_area).build_cartesian_2d(CategoryAxis::new(n), y_spec).map_err(draw_err)?;

    let fx = |v: &f64| {
        let i = v.round();
        if i >= 0.0 && (i as usize) < n { c.categories[i as usize].clone() } else { String::new() }
    };
    let fy = |v: &f64| fmt_y(*v);
    let mut mesh = cc.configure_mesh();
    style_mesh(&mut mesh, look, labels, &fx, &fy);
    mesh.disable_x_mesh();
    if !c.y_label.is_empty() {
        mesh.y_desc(&c.y_label);
    }
    mesh.draw().map_err(draw_err)?;

    let g = c.groups.len();
    let slot = 0.8 / g as f64;
    let base = if c.log_y { y.start } else { 0.0f64.clamp(y.start, y.end) };
    // Value labels only when they fit in a bar slot.
    let slot_px = f64::from(cc.plotting_area().dim_in_pixel().0) / n as f64 * slot;
    let values = c.groups.iter().flat_map(|(_, vs)| vs.iter().flatten()).map(|v| fmt_value(*v));
    let widest = widest_text(area, values, &look.font(Look::NOTE).into())?;
    let show_values = f64::from(widest) <= slot_px * 1.15;
    let centre = |gi: usize, ci: usize| ci as f64 - 0.4 + (gi as f64 + 0.5) * slot;

    for (gi, (name, values)) in c.groups.iter().enumerate() {
        let color = palette(gi);
        let bars = values.iter().enumerate().filter_map(|(ci, v)| {
            v.map(|v| {
                let half = slot * 0.44;
                Rectangle::new([(centre(gi, ci) - half, base), (centre(gi, ci) + half, v)], color.filled())
            })
        });
        let anno = cc.draw_series(bars).map_err(draw_err)?;
        if !name.is_empty() {
            let s = look.px(7.0) as i32;
            anno.label(name).legend(move |(x, y)| Rectangle::new([(x, y - s), (x + 2 * s, y + s)], color.filled()));
        }
        for (ci, v) in values.iter().enumerate() {
            let (text, at, pos, dy, color) = match v {
                Some(v) if show_values => {
                    let below = *v < base;
                    let pos = Pos::new(HPos::Center, if below { VPos::Top } else { VPos::Bottom });
                    (fmt_value(*v), *v, pos, if below { 4 } else { -4 }, BLACK)
                }
                Some(_) => continue,
                None => ("n/a".to_string(), base, Pos::new(HPos::Center, VPos::Bottom), -4, NOTE_COLOR),
            };
            let text = Text::new(text, (0, dy), look.font(Look::NOTE).color(&color).pos(pos));
            cc.draw_series(std::iter::once(EmptyElement::at((centre(gi, ci), at)) + text)).map_err(draw_err)?;
        }
    }
    if !has_data {
        let mid_y = if c.log_y { (y.start * y.end).sqrt() } else { (y.start + y.end) / 2.0 };
        let style = look.font(Look::CAPTION).color(&NOTE_COLOR).pos(Pos::new(HPos::Center, VPos::Center));
        cc.draw_series(std::iter::once(Text::new("no data", ((n as f64 - 1.0) / 2.0, mid_y), style))).map_err(draw_err)?;
    }
    if c.groups.iter().any(|(name, _)| !name.is_empty()) {
        draw_legend(&mut cc, look)?;
    }
    Ok(())
}

/// Category slots are [i - 0.5, i + 0.5] on an f64 axis (so bars can sit at fractional offsets),
/// with ticks only at the slot centres. Own type because plotters' `with_key_points` on f64 has no label formatter.
struct CategoryAxis {
    n: usize,
    inner: RangedCoordf64,
}

impl CategoryAxis {
    fn new(n: usize) -> Self {
        Self { n, inner: (-0.5..n as f64 - 0.5).into() }
    }
}

impl Ranged for CategoryAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() { Vec::new() } else { (0..self.n).map(|i| i as f64).collect() }
    }
    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// "0.500" -> "0.5", "2.000" -> "2", "-0" -> "0".
fn trim_zeros(s: String) -> String {
    let t = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if t == "-0" { "0".to_string() } else { t.to_string() }
}

/// Scientific with `sig` significant digits and no trailing zeros: 3.2886e-4 (sig 4) -> "3.289e-4".
fn fmt_sci(v: f64, sig: usize) -> String {
    let s = format!("{:.*e}", sig.saturating_sub(1), v);
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{}", trim_zeros(m.to_string()), e),
        None => s,
    }
}

/// Tick label for a linear axis: enough decimals for plotters' 1/2/5 steps, no float noise like 0.30000000000000004.
fn fmt_linear(v: f64, axis: &Range<f64>) -> String {
    let span = (axis.end - axis.start).abs();
    let mag = axis.start.abs().max(axis.end.abs());
    if v == 0.0 || v.abs() < span * 1e-9 {
        return "0".to_string();
    }
    if !(1e-3..1e6).contains(&mag) {
        let sig = ((mag / span).log10().ceil() as i64 + 2).clamp(2, 10) as usize;
        return fmt_sci(v, sig);
    }
    let decimals = ((-span.log10()).ceil() as i64 + 2).clamp(0, 12) as usize;
    trim_zeros(format!("{v:.decimals$}"))
}

/// Tick label for a log axis: plain if the whole axis lies within 0.001..10^4, otherwise all like "2e-4"
/// (one notation per axis reads better than "1e-4 ... 0.001").
fn fmt_log(v: f64, axis: &Range<f64>) -> String {
    let a = v.abs();
    if axis.start >= 1e-3 * (1.0 - 1e-9) && axis.end < 1e4 {
        let decimals = (2 - a.log10().floor() as i64).clamp(0, 6) as usize;
        trim_zeros(format!("{v:.decimals$}"))
    } else {
        fmt_sci(v, 3)
    }
}

/// Value printed on a bar: 4 significant digits, enough to compare against a paper's table.
fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-2..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i64).clamp(0, 8) as usize;
        trim_zeros(format!("{v:.decimals$}"))
    } else {
        fmt_sci(v, 4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory per test, so parallel tests never share files.
    fn temp_dir(name: &str) -> PathBuf {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("plot-test-{}-{name}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Asserts a PNG signature and returns the IHDR width and height.
    fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert!(bytes.len() > 24, "file too short");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        (be(16), be(20))
    }

    fn sine(label: &str, phase: f64) -> Series {
        Series::new(label, (0..200).map(|i| f64::from(i) * 0.01).map(|t| (t, (t * 6.0 + phase).sin() * 12.0)).collect())
    }

    fn sample_charts() -> Vec<Chart> {
        let mut a = Chart::new("Force", "t [s]", "F [N]");
        a.series = vec![sine("measured", 0.0), sine("model", 0.3)];
        a.references = vec![Reference { label: "limit 10 N".into(), y: 10.0 }];
        a.markers = vec![("impact".into(), 0.5)];
        let mut b = Chart::new("Error", "t [s]", "|e| [m]");
        b.series = vec![Series::new("error", (1..100).map(|i| (f64::from(i) * 0.02, 1e-3 / f64::from(i))).collect())];
        b.log_y = true;
        vec![a, b]
    }

    fn clean(dir: &Path) {
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn writes_stacked_png_of_requested_size() {
        let dir = temp_dir("stacked");
        let path = dir.join("motion.png");
        write_png(&path, "Run 1", &sample_charts(), 1200, 400).unwrap();
        assert_eq!(png_size(&path), (1200, 800));
        clean(&dir);
    }

    #[test]
    fn writes_bar_png_of_requested_size() {
        let dir = temp_dir("bars");
        let path = dir.join("bars.png");
        let chart = BarChart {
            title: "Position error".into(),
            y_label: "error [m]".into(),
            categories: vec!["0 %".into(), "-10 %".into()],
            groups: vec![("ours".into(), vec![Some(1e-4), Some(2e-4)]), ("paper".into(), vec![None, Some(3e-4)])],
            log_y: true,
        };
        write_bar_png(&path, &chart, 800, 500).unwrap();
        assert_eq!(png_size(&path), (800, 500));
        let linear = BarChart { log_y: false, ..chart };
        write_bar_png(&path, &linear, 640, 480).unwrap();
        assert_eq!(png_size(&path), (640, 480));
        clean(&dir);
    }

    #[test]
    fn degenerate_inputs_render_without_panicking() {
        let dir = temp_dir("degenerate");
        let path = dir.join("d.png");
        let constant = Series::new("flat", vec![(1.0, 5.0), (1.0, 5.0)]);
        let single = Series::new("", vec![(0.0, 0.0)]);
        let huge = Series::new("huge", vec![(0.0, 1e300), (1.0, -1e300)]);
        let tiny = Series::new("tiny", vec![(1e9, 1.0), (1e9 + 1e-7, 1.0 + 1e-15)]);
        let charts = vec![
            Chart { series: vec![constant, single], ..Chart::default() },
            Chart { series: vec![Series::new("empty", vec![])], ..Chart::default() },
            Chart { log_y: true, ..Chart::default() },
            Chart { series: vec![huge], ..Chart::default() },
            Chart { series: vec![tiny], log_y: false, ..Chart::default() },
            Chart { references: vec![Reference { label: "only".into(), y: 3.0 }], markers: vec![("m".into(), 2.0)], ..Chart::default() },
        ];
        write_png(&path, "", &charts, 600, 200).unwrap();
        assert_eq!(png_size(&path), (600, 1200));
        let empty_bars =
            BarChart { categories: vec!["a".into()], groups: vec![("g".into(), vec![None])], log_y: true, ..BarChart::default() };
        write_bar_png(&path, &empty_bars, 400, 300).unwrap();
        let zero_bars = BarChart { categories: vec!["a".into()], groups: vec![("g".into(), vec![Some(0.0)])], ..BarChart::default() };
        write_bar_png(&path, &zero_bars, 400, 300).unwrap();
        clean(&dir);
    }

    #[test]
    fn empty_chart_list_is_an_error() {
        let dir = temp_dir("empty");
        let path = dir.join("none.png");
        let err = write_png(&path, "t", &[], 800, 300).unwrap_err();
        assert!(matches!(err.kind, PlotErrorKind::NoCharts));
        assert!(err.to_string().starts_with(&format!("cannot write {}: ", path.display())), "{err}");
        assert!(!path.exists(), "nothing may be written for bad input");
        clean(&dir);
    }

    #[test]
    fn nan_is_an_error_naming_series_and_chart() {
        let dir = temp_dir("nan");
        let path = dir.join("nan.png");
        let mut charts = sample_charts();
        charts[1].series.push(Series::new("velocity", vec![(0.0, 1.0), (0.1, f64::NAN)]));
        let err = write_png(&path, "", &charts, 800, 300).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err.kind, PlotErrorKind::NonFinite { .. }), "{msg}");
        assert!(msg.contains("\"velocity\"") && msg.contains("\"Error\"") && msg.contains("point 1"), "{msg}");
        assert!(!path.exists());
        clean(&dir);
    }

    #[test]
    fn log_axis_with_zero_is_an_error() {
        let dir = temp_dir("log0");
        let path = dir.join("log.png");
        let mut charts = sample_charts();
        charts[1].series[0].points.push((3.0, 0.0));
        let err = write_png(&path, "", &charts, 800, 300).unwrap_err();
        assert!(matches!(err.kind, PlotErrorKind::NonPositiveOnLog { .. }), "{err}");
        assert!(err.to_string().contains("\"error\""), "{err}");
        let bars =
            BarChart { categories: vec!["a".into()], groups: vec![("paper".into(), vec![Some(-1.0)])], log_y: true, ..BarChart::default() };
        let err = write_bar_png(&path, &bars, 400, 300).unwrap_err();
        assert!(matches!(err.kind, PlotErrorKind::NonPositiveOnLog { .. }) && err.to_string().contains("\"paper\""), "{err}");
        clean(&dir);
    }

    #[test]
    fn unwritable_path_is_an_io_error_naming_the_file() {
        let dir = temp_dir("unwritable");
        let path = dir.join("missing-subdir").join("motion.png");
        let err = write_png(&path, "", &sample_charts(), 800, 300).unwrap_err();
        assert!(matches!(err.kind, PlotErrorKind::Io(_)), "{err}");
        assert!(err.to_string().contains("missing-subdir"), "{err}");
        assert!(std::error::Error::source(&err).is_some());
        clean(&dir);
    }

    #[test]
    fn other_bad_input_is_rejected() {
        let dir = temp_dir("bad");
        let png = dir.join("x.png");
        let bad_size = write_png(&png, "", &sample_charts(), 10, 300).unwrap_err();
        assert!(matches!(bad_size.kind, PlotErrorKind::BadSize { .. }));
        let overflow = write_png(&png, "", &sample_charts(), 1000, u32::MAX).unwrap_err();
        assert!(matches!(overflow.kind, PlotErrorKind::BadSize { .. }));
        let not_png = write_png(&dir.join("x.jpg"), "", &sample_charts(), 800, 300).unwrap_err();
        assert!(matches!(not_png.kind, PlotErrorKind::NotPng));
        let ragged =
            BarChart { categories: vec!["a".into(), "b".into()], groups: vec![("g".into(), vec![Some(1.0)])], ..Default::default() };
        let err = write_bar_png(&png, &ragged, 400, 300).unwrap_err();
        assert!(matches!(err.kind, PlotErrorKind::BadBarChart { .. }) && err.to_string().contains("\"g\""), "{err}");
        let no_cats = BarChart::default();
        assert!(matches!(write_bar_png(&png, &no_cats, 400, 300).unwrap_err().kind, PlotErrorKind::BadBarChart { .. }));
        let inf_marker = Chart { markers: vec![("impact".into(), f64::INFINITY)], ..Chart::default() };
        let err = write_png(&png, "", &[inf_marker], 400, 300).unwrap_err();
        assert!(err.to_string().contains("marker \"impact\""), "{err}");
        assert!(!png.exists());
        clean(&dir);
    }

    #[test]
    fn tick_formatting_is_tidy() {
        assert_eq!(fmt_linear(0.30000000000000004, &(0.0..1.0)), "0.3");
        assert_eq!(fmt_linear(250.0, &(0.0..1000.0)), "250");
        assert_eq!(fmt_linear(1e-17, &(-1.0..1.0)), "0");
        assert_eq!(fmt_linear(2.5e-4, &(0.0..6e-4)), "2.5e-4");
        assert_eq!(fmt_log(1e-3, &(1e-4..2e-3)), "1e-3");
        assert_eq!(fmt_log(0.002, &(1e-3..1.0)), "0.002");
        assert_eq!(fmt_log(100.0, &(1.0..1000.0)), "100");
        assert_eq!(fmt_value(3.2886e-4), "3.289e-4");
        assert_eq!(fmt_value(12.5), "12.5");
    }
}
