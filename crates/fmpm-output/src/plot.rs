//! Line plots of global archives as PNG images (`fmpm plot`).
//!
//! [`GlobalTable`] reads a NairnMPM global archive back: the `#setName` line gives the column
//! names (quoted, tab-separated, after the `#setName` field), every other `#` line is skipped,
//! and each data row holds the time and one value per column; a column request may also join
//! columns with `+` to plot their sum (`Kinetic Energy+Strain Energy`, the total energy). [`Figure`] describes an image of
//! one or more [`Panel`]s stacked vertically, each with one line per [`Series`], and
//! [`Figure::render_png`] draws it with `plotters` and the embedded DejaVu Sans font, so no
//! system font is needed.
//!
//! ```no_run
//! use fmpm_output::plot::{Figure, GlobalTable, Panel, Series};
//! let table = GlobalTable::read("out/run.global".as_ref())?;
//! let points = table.series("Kinetic Energy").expect("a column");
//! let mut figure = Figure::new(1200, 800);
//! figure.panels.push(Panel {
//!     y_label: "Kinetic Energy".into(),
//!     series: vec![Series { label: "run: Kinetic Energy".into(), points }],
//! });
//! figure.render_png("energy.png".as_ref())?;
//! # Ok::<(), fmpm_output::plot::PlotError>(())
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;

/// A global archive read back: column names and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalTable {
    /// Column names from `#setName`, without the time column.
    pub names: Vec<String>,
    /// Rows: the time, then one value per column.
    pub rows: Vec<Vec<f64>>,
}

/// Why a global archive's text could not be read as a table.
#[derive(Debug, Clone, PartialEq)]
pub enum TableError {
    /// The file holds nothing but white space.
    Empty,
    /// The `#setName` line is there but no data row follows.
    NoRows,
    /// Data rows without a `#setName` line.
    NoHeader,
    /// A bad line (1-based line number).
    Line {
        /// The line number, counting from 1.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Empty => write!(f, "the file is empty"),
            TableError::NoRows => write!(f, "the file has a #setName line but no data rows"),
            TableError::NoHeader => write!(f, "the file has no #setName line"),
            TableError::Line { line, message } => write!(f, "line {line}: {message}"),
        }
    }
}

impl std::error::Error for TableError {}

impl GlobalTable {
    /// Parses the text of a global archive.
    ///
    /// Rows must have the time and exactly one value per named column; values are parsed as
    /// `f64` (C's `nan` and `inf` included).
    pub fn parse(text: &str) -> Result<Self, TableError> {
        let mut names: Option<Vec<String>> = None;
        let mut rows = Vec::new();
        let mut blank = true;
        for (n, line) in text.lines().enumerate() {
            let line_no = n + 1;
            let trimmed = line.trim();
            if trimmed.is_empty() {
                continue;
            }
            blank = false;
            if let Some(rest) = trimmed.strip_prefix("#setName") {
                if names.is_some() {
                    return Err(TableError::Line {
                        line: line_no,
                        message: "a second #setName line".into(),
                    });
                }
                names = Some(
                    rest.split('\t')
                        .map(|s| s.trim().trim_matches('"').to_string())
                        .filter(|s| !s.is_empty())
                        .collect(),
                );
                continue;
            }
            if trimmed.starts_with('#') {
                continue;
            }
            let Some(names) = &names else {
                return Err(TableError::NoHeader);
            };
            let row = trimmed
                .split_whitespace()
                .map(|s| {
                    s.parse::<f64>().map_err(|_| TableError::Line {
                        line: line_no,
                        message: format!("{s:?} is not a number"),
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            if row.len() != names.len() + 1 {
                return Err(TableError::Line {
                    line: line_no,
                    message: format!(
                        "{} values, expected {} (the time and {} column{})",
                        row.len(),
                        names.len() + 1,
                        names.len(),
                        if names.len() == 1 { "" } else { "s" }
                    ),
                });
            }
            rows.push(row);
        }
        match names {
            None if blank => Err(TableError::Empty),
            None => Err(TableError::NoHeader),
            Some(_) if rows.is_empty() => Err(TableError::NoRows),
            Some(names) => Ok(GlobalTable { names, rows }),
        }
    }

    /// Reads and parses a global archive file.
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let text = std::fs::read_to_string(path).map_err(|e| PlotError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::parse(&text).map_err(|error| PlotError::Table {
            path: path.to_path_buf(),
            error,
        })
    }

    /// The index of a column among [`names`](Self::names): an exact match, else the only match
    /// that ignores ASCII case.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        let name = name.trim();
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return Some(i);
        }
        let mut folded = self
            .names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.eq_ignore_ascii_case(name));
        match (folded.next(), folded.next()) {
            (Some((i, _)), None) => Some(i),
            _ => None,
        }
    }

    /// The columns a request names: one column ([`column_index`](Self::column_index)), or, for
    /// a name that is no column but joins columns with `+` (`Kinetic Energy+Strain Energy`),
    /// those columns. The error is the (first) name that is not there.
    pub fn resolve(&self, name: &str) -> Result<Vec<usize>, String> {
        if let Some(i) = self.column_index(name) {
            return Ok(vec![i]);
        }
        if !name.contains('+') {
            return Err(name.trim().to_string());
        }
        name.split('+')
            .map(|part| {
                self.column_index(part)
                    .ok_or_else(|| part.trim().to_string())
            })
            .collect()
    }

    /// (time, value) for every row of a column (or the sum of columns joined by `+`), or
    /// `None` when a column is not there.
    pub fn series(&self, name: &str) -> Option<Vec<(f64, f64)>> {
        let columns = self.resolve(name).ok()?;
        Some(
            self.rows
                .iter()
                .map(|r| (r[0], columns.iter().map(|&i| r[i + 1]).sum()))
                .collect(),
        )
    }

    /// Like [`series`](Self::series), with an error that names the missing column and lists
    /// the columns the file has.
    pub fn series_or_error(&self, name: &str, path: &Path) -> Result<Vec<(f64, f64)>, PlotError> {
        let missing = match self.resolve(name) {
            Ok(_) => return Ok(self.series(name).expect("resolved")),
            Err(m) => m,
        };
        Err(PlotError::MissingColumn {
            path: path.to_path_buf(),
            column: missing,
            available: self.names.clone(),
        })
    }
}

/// Why a plot could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// A file could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A file is not a usable global archive.
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        error: TableError,
    },
    /// A requested column is not in a file.
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column asked for.
        column: String,
        /// The columns the file has.
        available: Vec<String>,
    },
    /// The figure itself is not valid (no panels, zero size).
    Figure(String),
    /// Drawing or writing the image failed.
    Render {
        /// The image file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

impl PlotError {
    /// True for errors in what was asked (files, columns, sizes), false when the image could
    /// not be drawn or written.
    pub fn is_input(&self) -> bool {
        !matches!(self, PlotError::Render { .. })
    }
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Read { path, message } => {
                write!(f, "cannot read {}: {message}", path.display())
            }
            PlotError::Table { path, error } => {
                write!(
                    f,
                    "{} is not a usable global archive: {error}",
                    path.display()
                )
            }
            PlotError::MissingColumn {
                path,
                column,
                available,
            } => {
                let list = available
                    .iter()
                    .map(|c| format!("\"{c}\""))
                    .collect::<Vec<_>>()
                    .join(", ");
                write!(
                    f,
                    "{} has no column \"{column}\"; its columns are: {list}",
                    path.display()
                )
            }
            PlotError::Figure(message) => write!(f, "{message}"),
            PlotError::Render { path, message } => {
                write!(f, "cannot draw {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for PlotError {}

/// One line: a legend label and (x, y) points. Non-finite points are left out (and, on a
/// logarithmic axis, values ≤ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub label: String,
    /// (x, y) in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// One chart: its y-axis label and its lines. The n-th series of every panel gets the same
/// colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The y-axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// An image of panels stacked vertically, sharing the x label.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// A title above all panels.
    pub title: Option<String>,
    /// The x-axis label, drawn under the bottom panel.
    pub x_label: String,
    /// Logarithmic y axes.
    pub log_y: bool,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// Line colours (Matplotlib's "tab10"), by series index.
pub const PALETTE: [RGBColor; 10] = [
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

/// Registers DejaVu Sans as plotters' "sans-serif" font, once.
fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        // The embedded font is valid; a failure would show as missing text, not a panic.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

impl Figure {
    /// An empty figure of the given size, x label "time", linear axes.
    pub fn new(width: u32, height: u32) -> Self {
        Figure {
            title: None,
            x_label: "time".into(),
            log_y: false,
            width,
            height,
            panels: Vec::new(),
        }
    }

    /// Draws the figure into a PNG file (the path must end in `.png`), creating its folder.
    pub fn render_png(&self, path: &Path) -> Result<(), PlotError> {
        if self.panels.is_empty() {
            return Err(PlotError::Figure("nothing to plot: no panels".into()));
        }
        if self.width < 100 || self.height < 100 {
            return Err(PlotError::Figure(format!(
                "the image is too small ({} x {}); it must be at least 100 x 100 pixels",
                self.width, self.height
            )));
        }
        let png = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            return Err(PlotError::Figure(format!(
                "{}: the output must be a .png file",
                path.display()
            )));
        }
        register_fonts();
        let render = |e: &dyn fmt::Display| PlotError::Render {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        crate::paths::create_parent(path).map_err(|e| render(&e))?;
        let root = BitMapBackend::new(path, (self.width, self.height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| render(&e))?;
        let font = font_size(self.width, self.height);
        let body = match &self.title {
            Some(t) => root
                .titled(t, ("sans-serif", font * 1.4))
                .map_err(|e| render(&e))?,
            None => root.clone(),
        };
        let areas = body.split_evenly((self.panels.len(), 1));
        let x_range = self.x_range();
        // Legends go inside their plots where they fit; when one does not, every panel's
        // legend goes in a column to the right, so that the plots stay aligned.
        let mut places: Vec<Option<_>> = Vec::with_capacity(self.panels.len());
        let mut sizes = Vec::with_capacity(self.panels.len());
        for (i, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let layout = PanelLayout::new(font, i + 1 == self.panels.len());
            let size = legend_size(panel, font);
            let (pw, ph) = layout.plot_size(area.dim_in_pixel());
            let frac = ((size.0 / pw).min(1.0), (size.1 / ph).min(1.0));
            places.push(place_legend(
                panel,
                x_range,
                y_range(panel, self.log_y),
                self.log_y,
                frac,
            ));
            sizes.push(size);
        }
        let outside = places.iter().any(Option::is_none);
        let column = if outside {
            sizes.iter().map(|s| s.0).fold(0.0, f64::max) + font * 0.5
        } else {
            0.0
        };
        for (i, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let bottom = i + 1 == self.panels.len();
            let (chart_area, legend_area) = if outside {
                let (w, _) = area.dim_in_pixel();
                let (a, b) = area.split_horizontally((f64::from(w) - column).max(1.0) as i32);
                (a, Some(b))
            } else {
                (area.clone(), None)
            };
            let (inside, (lo, hi)) = match (outside, places[i].take()) {
                (false, Some((pos, y))) => (Some(pos), y),
                _ => (None, y_range(panel, self.log_y)),
            };
            let result = if self.log_y {
                let spec = (lo..hi).log_scale();
                draw_panel(
                    &chart_area,
                    panel,
                    x_range,
                    spec,
                    (lo, hi),
                    self,
                    bottom,
                    font,
                    inside,
                )
            } else {
                draw_panel(
                    &chart_area,
                    panel,
                    x_range,
                    lo..hi,
                    (lo, hi),
                    self,
                    bottom,
                    font,
                    inside,
                )
            };
            result.map_err(|e| render(&e))?;
            if let Some(legend_area) = legend_area {
                let top = PanelLayout::new(font, bottom).margin;
                draw_legend(&legend_area, panel, font, top, sizes[i]).map_err(|e| render(&e))?;
            }
        }
        root.present().map_err(|e| render(&e))?;
        Ok(())
    }

    /// The x range over every finite point of every panel, padded when it is a single value.
    fn x_range(&self) -> (f64, f64) {
        let xs = self
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| &s.points)
            .map(|p| p.0)
            .filter(|x| x.is_finite());
        let (lo, hi) = min_max(xs).unwrap_or((0.0, 1.0));
        // Times that start just after 0 (the end of the first step) start the axis at 0.
        let lo = if lo > 0.0 && lo < 0.05 * (hi - lo) {
            0.0
        } else {
            lo
        };
        pad_linear(lo, hi, 0.0)
    }
}

/// The base font size in pixels: 16 px on an 800-pixel side, scaled with the smaller side.
fn font_size(width: u32, height: u32) -> f64 {
    (f64::from(width.min(height)) / 800.0 * 16.0).clamp(10.0, 48.0)
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Pads [lo, hi] by `frac` of its span on each side; a single value gets ±10 % (or ±1 at 0).
fn pad_linear(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 1e-12 * lo.abs().max(hi.abs()) && span > 0.0 {
        (lo - frac * span, hi + frac * span)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    }
}

/// Whether a point is drawn on this axis type.
fn drawable(p: &(f64, f64), log: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log || p.1 > 0.0)
}

/// The y range of a panel, padded by 5 % (a factor on a logarithmic axis).
fn y_range(panel: &Panel, log: bool) -> (f64, f64) {
    let ys = panel
        .series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| drawable(p, log))
        .map(|p| p.1);
    match (min_max(ys), log) {
        (None, false) => (0.0, 1.0),
        (None, true) => (1.0, 10.0),
        (Some((lo, hi)), false) => pad_linear(lo, hi, 0.05),
        (Some((lo, hi)), true) => {
            if hi / lo < 1.0 + 1e-9 {
                (lo / 2.0, hi * 2.0)
            } else {
                let f = (hi / lo).powf(0.05);
                (lo / f, hi * f)
            }
        }
    }
}

/// Tick labels for an axis from `lo` to `hi`: plain decimals with as many places as the tick
/// spacing needs, or scientific notation for very large or small magnitudes.
fn tick_label(v: f64, lo: f64, hi: f64, log: bool) -> String {
    if log {
        return significant(v, 3);
    }
    let step = (hi - lo).abs() / 10.0;
    let mag = lo.abs().max(hi.abs());
    if step <= 0.0 || !step.is_finite() || mag == 0.0 {
        return significant(v, 4);
    }
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if !(1e-3..1e5).contains(&mag) {
        let digits = ((mag / step).log10().floor() as i32 + 1).clamp(1, 6) as usize;
        let s = format_sci(v, digits - 1);
        return match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
            None => s,
        };
    }
    let places = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
    trim_zeros(&format!("{v:.places$}")).to_string()
}

/// `v` in scientific notation with `places` decimals in the mantissa: `6.7e-3`.
fn format_sci(v: f64, places: usize) -> String {
    if v == 0.0 {
        return "0".into();
    }
    format!("{v:.places$e}")
}

/// `v` with at most `n` significant digits, trailing zeros dropped.
fn significant(v: f64, n: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let exp = v.abs().log10().floor() as i32;
    if !(-3..5).contains(&exp) {
        let s = format!("{:.*e}", n - 1, v);
        let (mantissa, e) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = trim_zeros(mantissa);
        return format!("{mantissa}e{e}");
    }
    let places = (n as i32 - 1 - exp).max(0) as usize;
    trim_zeros(&format!("{v:.places$}")).to_string()
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The corner of the plot with the fewest points in it, for the legend.
fn legend_corner(
    panel: &Panel,
    x: (f64, f64),
    y: (f64, f64),
    log: bool,
    (w, h): (f64, f64),
) -> (SeriesLabelPosition, usize) {
    let fy = |v: f64| {
        if log {
            (v.ln() - y.0.ln()) / (y.1.ln() - y.0.ln())
        } else {
            (v - y.0) / (y.1 - y.0)
        }
    };
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    // Normalised points along the lines, 16 per segment so that steep segments count too.
    let mut samples = Vec::new();
    for s in &panel.series {
        for run in s.points.split(|p| !drawable(p, log)) {
            let norm: Vec<(f64, f64)> = run
                .iter()
                .map(|p| ((p.0 - x.0) / (x.1 - x.0), fy(p.1)))
                .collect();
            samples.extend(norm.first().copied());
            for seg in norm.windows(2) {
                for k in 1..=16 {
                    let t = f64::from(k) / 16.0;
                    samples.push((
                        seg[0].0 + t * (seg[1].0 - seg[0].0),
                        seg[0].1 + t * (seg[1].1 - seg[0].1),
                    ));
                }
            }
        }
    }
    let count = |right: bool, upper: bool| {
        samples
            .iter()
            .filter(|&&(px, py)| {
                let in_x = if right { px >= 1.0 - w } else { px <= w };
                let in_y = if upper { py >= 1.0 - h } else { py <= h };
                in_x && in_y
            })
            .count()
    };
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, right, upper) in corners {
        let n = count(right, upper);
        if n < best.1 {
            best = (pos, n);
        }
    }
    best
}

/// Where the legend goes inside the plot, and the y range that leaves room for it: the
/// emptiest corner when one is free of lines, else the top right with the y range raised above
/// the lines by the legend's height; `None` when the legend would take more than 40 % of the
/// plot's height or half its width. `frac` is the legend's size as a fraction of the plot's.
fn place_legend(
    panel: &Panel,
    x: (f64, f64),
    y: (f64, f64),
    log: bool,
    frac: (f64, f64),
) -> Option<(SeriesLabelPosition, (f64, f64))> {
    let (pos, hits) = legend_corner(panel, x, y, log, frac);
    if hits == 0 {
        return Some((pos, y));
    }
    if frac.1 > 0.4 || frac.0 > 0.5 {
        return None;
    }
    // The lines keep the lower 1 - h (less a small gap) of the plot.
    let keep = 1.0 - frac.1 - 0.03;
    let hi = if log {
        y.0 * (y.1 / y.0).powf(1.0 / keep)
    } else {
        y.0 + (y.1 - y.0) / keep
    };
    Some((SeriesLabelPosition::UpperRight, (y.0, hi)))
}

/// `text` at `size` pixels, or smaller (down to 60 %), or cut short with "…", to be at most
/// `max` pixels wide: the text and its size.
fn fit_text(text: &str, size: f64, max: f64) -> (String, f64) {
    let width = |t: &str, s: f64| {
        ("sans-serif", s)
            .into_font()
            .box_size(t)
            .map_or(t.chars().count() as f64 * s * 0.55, |b| f64::from(b.0))
    };
    let w = width(text, size);
    if w <= max {
        return (text.to_string(), size);
    }
    let smaller = (size * max / w).max(size * 0.6);
    if width(text, smaller) <= max {
        return (text.to_string(), smaller);
    }
    let mut t = text.to_string();
    loop {
        t.pop();
        let kept = t.trim_end();
        let cut = format!("{kept}…");
        if kept.is_empty() || width(&cut, smaller) <= max {
            return (cut, smaller);
        }
    }
}

/// The legend font.
fn legend_font(font: f64) -> FontDesc<'static> {
    ("sans-serif", font * 0.9).into_font()
}

/// The legend box of a panel in pixels: a sample line, then the label, for every series.
fn legend_size(panel: &Panel, font: f64) -> (f64, f64) {
    let style = legend_font(font);
    let text = panel
        .series
        .iter()
        .map(|s| {
            style
                .box_size(&s.label)
                .map_or(s.label.chars().count() as f64 * font * 0.55, |b| {
                    f64::from(b.0)
                })
        })
        .fold(0.0, f64::max);
    let width = text + font * (1.6 + 0.5 + 2.0 * 0.6);
    let height = panel.series.len() as f64 * font * 1.25 + font * 1.2;
    (width, height)
}

/// Draws a legend box of `size` pixels at the top left of `area`, `top` pixels down.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    font: f64,
    top: f64,
    size: (f64, f64),
) -> Result<(), String> {
    let err = |e: &dyn fmt::Display| e.to_string();
    let pad = font * 0.6;
    let (x0, y0) = (0, top as i32);
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + size.0 as i32, y0 + size.1 as i32)],
        BLACK.mix(0.4).stroke_width(1),
    ))
    .map_err(|e| err(&e))?;
    let style = TextStyle::from(legend_font(font)).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let y = y0 + (pad + (i as f64 + 0.5) * font * 1.25) as i32;
        let x = x0 + pad as i32;
        let line = (font * 1.6) as i32;
        area.draw(&PathElement::new(
            vec![(x, y), (x + line, y)],
            color.stroke_width(3),
        ))
        .map_err(|e| err(&e))?;
        area.draw(&Text::new(
            s.label.clone(),
            (x + line + (font * 0.5) as i32, y),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// Pixel sizes around one panel's plot.
struct PanelLayout {
    margin: f64,
    margin_right: f64,
    x_label_area: f64,
    y_label_area: f64,
}

impl PanelLayout {
    fn new(font: f64, bottom: bool) -> Self {
        PanelLayout {
            margin: font * 0.8,
            margin_right: font * 2.0,
            x_label_area: font * if bottom { 3.2 } else { 1.8 },
            y_label_area: font * 6.5,
        }
    }

    /// The plot's size inside an area of `(w, h)` pixels.
    fn plot_size(&self, (w, h): (u32, u32)) -> (f64, f64) {
        (
            (f64::from(w) - self.margin - self.margin_right - self.y_label_area).max(1.0),
            (f64::from(h) - 2.0 * self.margin - self.x_label_area).max(1.0),
        )
    }
}

#[allow(clippy::too_many_arguments)]
fn draw_panel<DB, Y>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    x: (f64, f64),
    y_spec: Y,
    y: (f64, f64),
    figure: &Figure,
    bottom: bool,
    font: f64,
    legend: Option<SeriesLabelPosition>,
) -> Result<(), String>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let log = figure.log_y;
    let err = |e: &dyn fmt::Display| e.to_string();
    let layout = PanelLayout::new(font, bottom);
    let mut chart = ChartBuilder::on(area)
        .margin(layout.margin as u32)
        .margin_right(layout.margin_right as u32)
        .x_label_area_size(layout.x_label_area as u32)
        .y_label_area_size(layout.y_label_area as u32)
        .build_cartesian_2d(x.0..x.1, y_spec)
        .map_err(|e| err(&e))?;
    let (_, plot_h) = layout.plot_size(area.dim_in_pixel());
    let (y_desc, desc_size) = fit_text(&panel.y_label, font, plot_h);
    let x_fmt = |v: &f64| tick_label(*v, x.0, x.1, false);
    let y_fmt = |v: &f64| tick_label(*v, y.0, y.1, log);
    // About one y label per 1.8 lines of text and one x label per 8 characters.
    let (w, h) = area.dim_in_pixel();
    let y_labels = ((f64::from(h) / (font * 1.8)) as usize).clamp(3, 10);
    let x_labels = ((f64::from(w) / (font * 8.0)) as usize).clamp(2, 12);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&x_fmt)
        .x_labels(x_labels)
        .y_labels(y_labels)
        .y_label_formatter(&y_fmt)
        .y_desc(y_desc)
        .label_style(("sans-serif", font * 0.9))
        .axis_desc_style(("sans-serif", desc_size))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12));
    if bottom {
        let (plot_w, _) = layout.plot_size(area.dim_in_pixel());
        let (x_desc, _) = fit_text(&figure.x_label, font, plot_w);
        mesh.x_desc(x_desc);
    }
    mesh.draw().map_err(|e| err(&e))?;
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let style = color.stroke_width(2);
        // Break the line at points that cannot be drawn.
        let mut first = true;
        for run in s.points.split(|p| !drawable(p, log)) {
            if run.is_empty() {
                continue;
            }
            let anno = chart
                .draw_series(LineSeries::new(run.iter().copied(), style))
                .map_err(|e| err(&e))?;
            if first {
                let legend = (font * 1.6) as i32;
                anno.label(s.label.as_str()).legend(move |(lx, ly)| {
                    PathElement::new(vec![(lx, ly), (lx + legend, ly)], color.stroke_width(3))
                });
                first = false;
            }
        }
    }
    if let Some(legend) = legend {
        chart
            .configure_series_labels()
            .position(legend)
            .label_font(legend_font(font))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .margin((font * 0.6) as u32)
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_DISKS: &str = "#setColor\tblack\tblue\tred\n\
        #setName\t\"velx mat 1\"\t\"Kinetic Energy\"\t\"Strain Energy\"\n\
        0.031818\t2.500000e+03\t6.712500e-03\t1.032921e-35\n\
        0.509089\t2.500000e+03\t6.712500e-03\t1.426247e-34\n";

    #[test]
    fn parses_names_and_rows_of_a_nairnmpm_archive() {
        let t = GlobalTable::parse(TWO_DISKS).unwrap();
        assert_eq!(t.names, ["velx mat 1", "Kinetic Energy", "Strain Energy"]);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[1], [0.509089, 2500.0, 6.7125e-3, 1.426247e-34]);
        assert_eq!(
            t.series("Kinetic Energy").unwrap(),
            [(0.031818, 6.7125e-3), (0.509089, 6.7125e-3)]
        );
        assert_eq!(t.series("velx mat 1").unwrap()[0], (0.031818, 2500.0));
    }

    #[test]
    fn columns_match_exactly_then_ignoring_case() {
        let t = GlobalTable::parse(TWO_DISKS).unwrap();
        assert_eq!(t.column_index("Strain Energy"), Some(2));
        assert_eq!(t.column_index("kinetic energy"), Some(1));
        assert_eq!(t.column_index("sxx"), None);
        let both = GlobalTable::parse("#setName\t\"a\"\t\"A\"\n0\t1\t2\n").unwrap();
        assert_eq!(both.column_index("A"), Some(1));
        assert_eq!(both.column_index("a"), Some(0));
        let ambiguous = GlobalTable::parse("#setName\t\"ab\"\t\"AB\"\n0\t1\t2\n").unwrap();
        assert_eq!(ambiguous.column_index("Ab"), None);
    }

    #[test]
    fn columns_joined_by_plus_are_summed() {
        let t = GlobalTable::parse(TWO_DISKS).unwrap();
        let total = t.series("Kinetic Energy+Strain Energy").unwrap();
        assert_eq!(total[1], (0.509089, 6.7125e-3 + 1.426247e-34));
        assert_eq!(
            t.resolve(" kinetic energy + Strain Energy "),
            Ok(vec![1, 2])
        );
        let e = t
            .series_or_error("Kinetic Energy+Work Energy", Path::new("r.global"))
            .unwrap_err();
        assert!(e
            .to_string()
            .starts_with("r.global has no column \"Work Energy\";"));
        // A column whose name holds a '+' is taken whole.
        let plus = GlobalTable::parse("#setName\t\"a+b\"\t\"a\"\n0\t1\t2\n").unwrap();
        assert_eq!(plus.series("a+b").unwrap(), [(0.0, 1.0)]);
    }

    #[test]
    fn blank_lines_comments_and_non_finite_values_are_accepted() {
        let text = "\n#setName\t\"a\"\n# a comment\n\n1\tnan\n2\t-inf\n3\t4\n";
        let t = GlobalTable::parse(text).unwrap();
        assert_eq!(t.rows.len(), 3);
        assert!(t.rows[0][1].is_nan());
        assert_eq!(t.rows[1][1], f64::NEG_INFINITY);
    }

    #[test]
    fn empty_headerless_and_rowless_files_are_errors() {
        assert_eq!(GlobalTable::parse(""), Err(TableError::Empty));
        assert_eq!(GlobalTable::parse("  \n\n"), Err(TableError::Empty));
        assert_eq!(
            GlobalTable::parse("#setColor\tblack\n#setName\t\"a\"\n"),
            Err(TableError::NoRows)
        );
        assert_eq!(GlobalTable::parse("1\t2\n"), Err(TableError::NoHeader));
        assert_eq!(
            GlobalTable::parse("#setColor\tblack\n"),
            Err(TableError::NoHeader)
        );
    }

    #[test]
    fn bad_rows_name_their_line() {
        let short = GlobalTable::parse("#setName\t\"a\"\t\"b\"\n1\t2\t3\n4\t5\n").unwrap_err();
        assert_eq!(
            short.to_string(),
            "line 3: 2 values, expected 3 (the time and 2 columns)"
        );
        let word = GlobalTable::parse("#setName\t\"a\"\n1\tx\n").unwrap_err();
        assert_eq!(word.to_string(), "line 2: \"x\" is not a number");
        let twice = GlobalTable::parse("#setName\t\"a\"\n#setName\t\"a\"\n").unwrap_err();
        assert!(matches!(twice, TableError::Line { line: 2, .. }));
    }

    #[test]
    fn a_missing_column_lists_the_columns_the_file_has() {
        let t = GlobalTable::parse(TWO_DISKS).unwrap();
        let e = t
            .series_or_error("sxx", Path::new("a/run.global"))
            .unwrap_err();
        assert!(e.is_input());
        assert_eq!(
            e.to_string(),
            "a/run.global has no column \"sxx\"; its columns are: \"velx mat 1\", \
             \"Kinetic Energy\", \"Strain Energy\""
        );
    }

    #[test]
    fn tick_labels_use_the_places_the_spacing_needs() {
        assert_eq!(tick_label(0.5, 0.0, 1.0, false), "0.5");
        assert_eq!(tick_label(2.0, 0.0, 20.0, false), "2");
        assert_eq!(tick_label(0.0065, 0.006, 0.0068, false), "0.0065");
        assert_eq!(tick_label(0.007, 0.0, 0.0068, false), "0.007");
        assert_eq!(tick_label(6.7e-5, 0.0, 7e-5, false), "6.7e-5");
        assert_eq!(tick_label(2.5e5, 0.0, 3e5, false), "2.5e5");
        assert_eq!(tick_label(1e-17, -1.0, 1.0, false), "0");
        assert_eq!(tick_label(2e-5, 0.0, 7e-5, false), "2e-5");
        assert_eq!(tick_label(1e-4, 1e-6, 1e-2, true), "1e-4");
        assert_eq!(tick_label(20.0, 1.0, 100.0, true), "20");
        assert_eq!(significant(0.0123456, 3), "0.0123");
    }

    #[test]
    fn long_axis_labels_shrink_then_are_cut() {
        register_fonts();
        let (t, size) = fit_text("Kinetic Energy", 16.0, 1000.0);
        assert_eq!((t.as_str(), size), ("Kinetic Energy", 16.0));
        let (t, size) = fit_text("Kinetic Energy", 16.0, 80.0);
        assert_eq!(t, "Kinetic Energy");
        assert!((9.6..16.0).contains(&size), "{size}");
        let (t, size) = fit_text("Kinetic Energy+Strain Energy", 16.0, 100.0);
        assert!(t.ends_with('…') && t.len() < 28, "{t}");
        assert_eq!(size, 16.0 * 0.6);
    }

    #[test]
    fn ranges_are_padded_and_never_empty() {
        assert_eq!(pad_linear(2.0, 2.0, 0.05), (1.8, 2.2));
        assert_eq!(pad_linear(0.0, 0.0, 0.05), (-1.0, 1.0));
        let (lo, hi) = pad_linear(0.0, 10.0, 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        let panel = Panel {
            y_label: "y".into(),
            series: vec![Series {
                label: "s".into(),
                points: vec![(0.0, -1.0), (1.0, 0.0), (2.0, 1e-2), (3.0, 1.0)],
            }],
        };
        let (lo, hi) = y_range(&panel, true);
        assert!(lo < 1e-2 && lo > 5e-3 && hi > 1.0 && hi < 2.0, "{lo} {hi}");
    }

    #[test]
    fn renders_a_png_of_the_requested_size() {
        let dir = std::env::temp_dir().join(format!("fmpm-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let mut fig = Figure::new(400, 300);
        fig.title = Some("test".into());
        fig.panels.push(Panel {
            y_label: "y".into(),
            series: vec![Series {
                label: "a: y".into(),
                points: (0..50)
                    .map(|i| (i as f64, (i as f64 * 0.2).sin()))
                    .collect(),
            }],
        });
        fig.render_png(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 400);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 300);
        let not_png = fig.render_png(&dir.join("p.jpg")).unwrap_err();
        assert!(matches!(not_png, PlotError::Figure(_)));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
