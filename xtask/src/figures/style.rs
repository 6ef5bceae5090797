//! The shared look of the figures (fonts, sizes, colours, legends) and [`render`], which draws
//! one figure to both `STEM.svg` and `STEM.png`.
//!
//! Sizes are in pixels of the output image (the SVG uses the same pixel size as the PNG).
//! Text uses the system's "sans-serif" font through plotters' `ttf` feature (DejaVu Sans on
//! Debian): fontconfig finds it, opened when the first figure needs it ([`fonts`]), and the
//! FreeType compiled into the binary reads it.

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Font family of every text.
pub const FONT: &str = "sans-serif";
/// Font size of a figure's title (px).
pub const TITLE_SIZE: u32 = 32;
/// Font size of a panel's caption (px).
pub const CAPTION_SIZE: u32 = 21;
/// Font size of axis descriptions (px).
pub const LABEL_SIZE: u32 = 18;
/// Font size of tick labels (px).
pub const TICK_SIZE: u32 = 15;
/// Font size of legend entries (px).
pub const LEGEND_SIZE: u32 = 16;
/// Font size of notes ("no data", small print) (px).
pub const NOTE_SIZE: u32 = 18;
/// Height of the strip holding a figure's title (px).
pub const TITLE_HEIGHT: u32 = 56;
/// Height of the strip holding a panel's caption (px).
pub const CAPTION_HEIGHT: u32 = 32;
/// Margin around a chart's plotting area (px).
pub const MARGIN: u32 = 14;
/// Space for the x tick labels and the x axis description (px).
pub const X_LABEL_AREA: u32 = 52;
/// Space for the y tick labels and the y axis description (px).
pub const Y_LABEL_AREA: u32 = 72;

/// Radial interosseous medial fibres: deep red (as in the project's structure colours).
pub const RADIAL_INTEROSSEOUS_MEDIAL: RGBColor = RGBColor(200, 0, 0);
/// Ulnar interosseous medial fibres: light red.
pub const ULNAR_INTEROSSEOUS_MEDIAL: RGBColor = RGBColor(255, 90, 90);
/// Radial extensor lateral fibres: deep blue.
pub const RADIAL_EXTENSOR_LATERAL: RGBColor = RGBColor(0, 40, 210);
/// Ulnar extensor lateral fibres: light blue.
pub const ULNAR_EXTENSOR_LATERAL: RGBColor = RGBColor(70, 160, 255);
/// Structures that are none of the four bundles.
pub const OTHER_STRUCTURE: RGBColor = RGBColor(120, 120, 120);

/// The `full` model (hood and both layers of intercrossing fibres): teal.
pub const MODEL_FULL: RGBColor = RGBColor(0, 128, 118);
/// The `trivial` model (nothing joins the lateral bands to the medial band): amber.
pub const MODEL_TRIVIAL: RGBColor = RGBColor(214, 110, 0);
/// A model that is neither `full` nor `trivial`: purple.
pub const MODEL_OTHER: RGBColor = RGBColor(120, 60, 160);

/// Colours of data groups that have no colour of their own (conditions, solver groups):
/// a qualitative palette (Tableau 10), used in turn.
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

/// Thin reference lines (identity line, zero axes).
pub const REFERENCE_GREY: RGBColor = RGBColor(110, 110, 110);
/// Grid lines.
pub const GRID_GREY: RGBColor = RGBColor(225, 225, 225);
/// Cells or items whose value is undefined (NaN).
pub const UNDEFINED_GREY: RGBColor = RGBColor(165, 165, 165);
/// Notes and small print.
pub const NOTE_GREY: RGBColor = RGBColor(90, 90, 90);

/// The colour of one of the four fibre bundles, by structure name; [`OTHER_STRUCTURE`] for
/// any other name.
pub fn bundle_color(name: &str) -> RGBColor {
    match name {
        "radial_interosseous_medial_fibers" => RADIAL_INTEROSSEOUS_MEDIAL,
        "ulnar_interosseous_medial_fibers" => ULNAR_INTEROSSEOUS_MEDIAL,
        "radial_extensor_lateral_fibers" => RADIAL_EXTENSOR_LATERAL,
        "ulnar_extensor_lateral_fibers" => ULNAR_EXTENSOR_LATERAL,
        _ => OTHER_STRUCTURE,
    }
}

/// A structure name for people: `ulnar_interosseous_medial_fibers` becomes
/// `ulnar interosseous medial fibres`.
pub fn structure_label(name: &str) -> String {
    name.replace('_', " ").replace("fibers", "fibres")
}

/// The colour of a model (`full`, `trivial`, else [`MODEL_OTHER`]).
pub fn model_color(name: &str) -> RGBColor {
    match name {
        "full" => MODEL_FULL,
        "trivial" => MODEL_TRIVIAL,
        _ => MODEL_OTHER,
    }
}

/// `c` mixed with white: `f` = 0 gives `c`, 1 gives white.
pub fn lighten(c: RGBColor, f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 + (255.0 - v as f64) * f).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// `c` mixed with black: `f` = 0 gives `c`, 1 gives black.
pub fn darken(c: RGBColor, f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 * (1.0 - f)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// The shade of `base` for load number `i` of `n` (loads in increasing order): the first load
/// (2.9 N in the study) light, the last (5.9 N) dark; a single load gets `base` itself.
pub fn load_shade(base: RGBColor, i: usize, n: usize) -> RGBColor {
    if n <= 1 {
        return base;
    }
    let t = i.min(n - 1) as f64 / (n - 1) as f64; // 0 = first (light), 1 = last (dark)
    if t < 0.5 {
        lighten(base, 0.45 * (1.0 - 2.0 * t))
    } else {
        darken(base, 0.35 * (2.0 * t - 1.0))
    }
}

/// A load for people: `2.9 N`.
pub fn load_label(load_n: f64) -> String {
    format!("{} N", trim_number(load_n, 2))
}

/// `v` with at most `decimals` decimals and no trailing zeros: 2.90 -> `2.9`, 5 -> `5`.
pub fn trim_number(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Whether two loads (N) are the same load (within 1e-9 N).
pub fn same_load(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Whether the figures' text can be drawn: fontconfig, which finds the font, is not linked
/// but opened here (the first call), so that commands that draw nothing do not load it.
/// The error names the library and the package that provides it.
pub fn fonts() -> Result<(), String> {
    fontconfig_sys::statics::LIB_RESULT
        .as_ref()
        .map(|_| ())
        .map_err(|e| {
            format!(
                "the figures' text needs fontconfig (libfontconfig.so.1; Debian package \
                 libfontconfig1) and a sans-serif font (fonts-dejavu-core), and the library \
                 could not be opened: {e}"
            )
        })
}

/// A text style of the figures' font at `size` px, black.
pub fn text(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// A bold text style of the figures' font at `size` px, black.
///
/// Built with `FontDesc::new`: in plotters 0.3.7 `FontDesc::style` changes the style name
/// but keeps the regular face's glyphs, so the bitmap would not be bold.
pub fn bold(size: u32) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::from(FONT),
        size as f64,
        FontStyle::Bold,
    ))
    .color(&BLACK)
}

/// The size (px) that `s` takes in `style`, measured with the font (or estimated at 0.6 em
/// per character if the font cannot be loaded).
pub fn text_size(s: &str, style: &TextStyle) -> (u32, u32) {
    let estimate = || {
        let em = style.font.get_size();
        ((s.chars().count() as f64 * 0.6 * em) as u32, em as u32)
    };
    if fonts().is_err() {
        return estimate();
    }
    style.font.box_size(s).unwrap_or_else(|_| estimate())
}

/// A figure: something that draws itself on any plotters backend. [`render`] calls
/// [`Figure::draw`] once on an SVG backend and once on a bitmap backend.
pub trait Figure {
    /// Draws the figure on `root` (already filled white; `present` is called by [`render`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static;
}

/// Renders `figure` to `STEM.svg` and `STEM.png`, both `size` = (width, height) px.
///
/// `stem` is the output path without extension (a dot in its name is kept: `a/fig.v2` gives
/// `a/fig.v2.svg`). Each image is first drawn to a temporary file in the same folder,
/// `.NAME.PID.tmp.svg` and `.NAME.PID.tmp.png`, and both are renamed into place only after both
/// drew successfully; on any failure the temporary files are removed, so no half-written
/// figure is left behind. The folder must exist. Errors name the file concerned.
pub fn render<F: Figure + ?Sized>(
    stem: &Path,
    size: (u32, u32),
    figure: &F,
) -> Result<(), Box<dyn Error>> {
    let name = stem
        .file_name()
        .ok_or_else(|| format!("{}: a figure needs a file name", stem.display()))?
        .to_string_lossy()
        .into_owned();
    let dir = match stem.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let pid = std::process::id();
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let tmp_svg = dir.join(format!(".{name}.{pid}.tmp.svg"));
    let tmp_png = dir.join(format!(".{name}.{pid}.tmp.png"));
    let size = (size.0.max(1), size.1.max(1));
    fonts().map_err(|e| format!("{}: {e}", svg.display()))?;
    let result = (|| -> Result<(), Box<dyn Error>> {
        draw_to(SVGBackend::new(&tmp_svg, size).into_drawing_area(), figure)
            .map_err(|e| format!("{}: {e}", svg.display()))?;
        draw_to(
            BitMapBackend::new(&tmp_png, size).into_drawing_area(),
            figure,
        )
        .map_err(|e| format!("{}: {e}", png.display()))?;
        std::fs::rename(&tmp_svg, &svg).map_err(|e| format!("{}: {e}", svg.display()))?;
        std::fs::rename(&tmp_png, &png).map_err(|e| format!("{}: {e}", png.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp_svg);
        let _ = std::fs::remove_file(&tmp_png);
    }
    result
}

fn draw_to<DB: DrawingBackend, F: Figure + ?Sized>(
    root: DrawingArea<DB, Shift>,
    figure: &F,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    figure.draw(&root)?;
    root.present()?;
    Ok(())
}

/// Draws `title` in bold at the top of `area` and returns the area below it. The font is
/// [`TITLE_SIZE`], smaller (down to 16 px) if the title would not fit the width.
pub fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (top, rest) = area.split_vertically(TITLE_HEIGHT);
    let (w, h) = top.dim_in_pixel();
    let mut size = TITLE_SIZE;
    while size > 16 && text_size(title, &bold(size)).0 + 40 > w {
        size -= 1;
    }
    top.draw_text(
        title,
        &bold(size).pos(Pos::new(HPos::Center, VPos::Center)),
        (w as i32 / 2, h as i32 / 2 + 2),
    )?;
    Ok(rest)
}

/// The width (px) a figure needs for `title` at [`TITLE_SIZE`] with margins.
pub fn title_width(title: &str) -> u32 {
    text_size(title, &bold(TITLE_SIZE)).0 + 60
}

/// Draws `caption` centred at the top of `area` and returns the area below it.
pub fn draw_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (top, rest) = area.split_vertically(CAPTION_HEIGHT);
    let (w, h) = top.dim_in_pixel();
    top.draw_text(
        caption,
        &text(CAPTION_SIZE).pos(Pos::new(HPos::Center, VPos::Center)),
        (w as i32 / 2, h as i32 / 2 + 2),
    )?;
    Ok(rest)
}

/// Writes `note` in grey in the middle of `area` (e.g. "no data").
pub fn draw_note<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    note: &str,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    area.draw_text(
        note,
        &text(NOTE_SIZE)
            .color(&NOTE_GREY)
            .pos(Pos::new(HPos::Center, VPos::Center)),
        (w as i32 / 2, h as i32 / 2),
    )?;
    Ok(())
}

/// Draws `note` in grey in the upper third of a chart's plotting area, where it is less
/// likely to cover the origin, a reference line or data.
pub fn draw_chart_note<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    plotting_area: &DrawingArea<DB, CT>,
    note: &str,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let area = plotting_area.strip_coord_spec();
    let (_, h) = area.dim_in_pixel();
    draw_note(&area.split_vertically(h / 3).0, note)
}

/// What a legend entry shows before its label.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// A filled circle.
    Dot(RGBColor),
    /// A filled square.
    Square(RGBColor),
    /// A filled circle with a vertical whisker (median and percentile range).
    Whisker(RGBColor),
    /// An open circle.
    Ring(RGBColor),
    /// A cross (x).
    Cross(RGBColor),
    /// A line of the given width (px).
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A translucent filled box with an outline (an area).
    Area(RGBColor),
    /// A filled box (a histogram bar).
    Bar(RGBColor),
    /// Nothing: the label alone.
    None,
}

/// One legend entry: a mark and its label.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendItem {
    /// What is drawn before the label.
    pub mark: Mark,
    /// The label.
    pub label: String,
}

impl LegendItem {
    /// A legend entry.
    pub fn new(mark: Mark, label: impl Into<String>) -> Self {
        Self {
            mark,
            label: label.into(),
        }
    }
}

const MARK_W: i32 = 30;
const ITEM_GAP: i32 = 26;
const ROW_H: i32 = 26;

fn legend_rows(items: &[LegendItem], width: u32) -> Vec<Vec<(usize, i32)>> {
    let style = text(LEGEND_SIZE);
    let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
    let mut used = 0;
    for (i, it) in items.iter().enumerate() {
        let w = MARK_W + 6 + text_size(&it.label, &style).0 as i32;
        if rows.is_empty() || (used + ITEM_GAP + w > width as i32 - 20 && used > 0) {
            rows.push(Vec::new());
            used = 0;
        } else if used > 0 {
            used += ITEM_GAP;
        }
        rows.last_mut().expect("a row").push((i, w));
        used += w;
    }
    rows
}

/// The height (px) a legend strip of `items` takes in an area `width` px wide.
pub fn legend_height(items: &[LegendItem], width: u32) -> u32 {
    let n = legend_rows(items, width).len() as u32;
    if n == 0 { 0 } else { n * ROW_H as u32 + 12 }
}

/// Draws `items` as a legend strip at the top of `area`, in centred rows that wrap at the
/// area's width, and returns the area below it.
pub fn draw_legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[LegendItem],
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let h = legend_height(items, w);
    if h == 0 {
        return Ok(area.clone());
    }
    let (strip, rest) = area.split_vertically(h);
    let style = text(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in legend_rows(items, w).iter().enumerate() {
        let total: i32 =
            row.iter().map(|(_, w)| *w).sum::<i32>() + ITEM_GAP * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let y = 6 + r as i32 * ROW_H + ROW_H / 2;
        for &(i, iw) in row {
            draw_mark(&strip, items[i].mark, (x, y))?;
            strip.draw_text(&items[i].label, &style, (x + MARK_W + 6, y))?;
            x += iw + ITEM_GAP;
        }
    }
    Ok(rest)
}

/// Draws a legend mark whose left end is at `(x, y)` (pixels in `area`), `MARK_W` px wide.
fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mark: Mark,
    (x, y): (i32, i32),
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let c = (x + MARK_W / 2, y);
    match mark {
        Mark::Dot(col) => area.draw(&Circle::new(c, 6, col.filled()))?,
        Mark::Square(col) => area.draw(&Rectangle::new(
            [(c.0 - 6, c.1 - 6), (c.0 + 6, c.1 + 6)],
            col.filled(),
        ))?,
        Mark::Whisker(col) => {
            area.draw(&PathElement::new(
                vec![(c.0, c.1 - 11), (c.0, c.1 + 11)],
                col.stroke_width(2),
            ))?;
            area.draw(&Circle::new(c, 5, col.filled()))?;
        }
        Mark::Ring(col) => area.draw(&Circle::new(c, 7, col.stroke_width(2)))?,
        Mark::Cross(col) => {
            area.draw(&Cross::new(c, 6, col.stroke_width(2)))?;
        }
        Mark::Line(col, w) => area.draw(&PathElement::new(
            vec![(x, y), (x + MARK_W, y)],
            col.stroke_width(w),
        ))?,
        Mark::Dashed(col) => {
            for k in 0..3 {
                let x0 = x + k * 11;
                area.draw(&PathElement::new(
                    vec![(x0, y), (x0 + 7, y)],
                    col.stroke_width(2),
                ))?;
            }
        }
        Mark::Area(col) => {
            area.draw(&Rectangle::new(
                [(x + 2, y - 8), (x + MARK_W - 2, y + 8)],
                col.mix(0.3).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x + 2, y - 8), (x + MARK_W - 2, y + 8)],
                col.stroke_width(2),
            ))?;
        }
        Mark::Bar(col) => area.draw(&Rectangle::new(
            [(x + 4, y - 8), (x + MARK_W - 4, y + 8)],
            col.filled(),
        ))?,
        Mark::None => {}
    }
    Ok(())
}

/// The smallest and largest finite values of `values`, or `None` if there are none.
pub fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// An axis range covering `extent` (or `default` when `None`), widened by `pad` times its
/// span on each side, and to a span of at least `min_span` around its centre.
pub fn padded(
    extent: Option<(f64, f64)>,
    default: (f64, f64),
    pad: f64,
    min_span: f64,
) -> (f64, f64) {
    let (lo, hi) = extent.unwrap_or(default);
    let span = hi - lo;
    let (mut lo, mut hi) = (lo - pad * span, hi + pad * span);
    if hi - lo < min_span {
        let c = 0.5 * (lo + hi);
        lo = c - 0.5 * min_span;
        hi = c + 0.5 * min_span;
    }
    (lo, hi)
}

/// A tick label for `v` on an axis spanning `span`: like [`short_number`], but rounding
/// errors around zero (e.g. -1.1e-16) show as `0`.
pub fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        short_number(v)
    }
}

/// A short number for tick and cell labels: 3 significant digits at most, no trailing zeros.
pub fn short_number(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).clamp(0, 4) as usize;
        trim_number(v, decimals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shades_go_from_light_to_dark() {
        let b = RADIAL_INTEROSSEOUS_MEDIAL;
        let light = load_shade(b, 0, 2);
        let dark = load_shade(b, 1, 2);
        let sum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        assert!(sum(light) > sum(b) && sum(b) > sum(dark));
        assert_eq!(load_shade(b, 0, 1), b);
        assert_eq!(lighten(b, 1.0), RGBColor(255, 255, 255));
        assert_eq!(darken(b, 1.0), RGBColor(0, 0, 0));
    }

    #[test]
    fn numbers_and_ranges() {
        assert_eq!(trim_number(2.90, 2), "2.9");
        assert_eq!(load_label(5.9), "5.9 N");
        assert_eq!(short_number(0.123456), "0.123");
        assert_eq!(short_number(-12.34), "-12.3");
        assert_eq!(short_number(f64::NAN), "n/a");
        assert_eq!(
            finite_extent([f64::NAN, 1.0, -2.0, f64::INFINITY]),
            Some((-2.0, 1.0))
        );
        assert_eq!(finite_extent([f64::NAN]), None);
        let (lo, hi) = padded(Some((1.0, 1.0)), (0.0, 1.0), 0.1, 0.5);
        assert!((lo - 0.75).abs() < 1e-12 && (hi - 1.25).abs() < 1e-12);
        assert_eq!(
            structure_label("ulnar_extensor_lateral_fibers"),
            "ulnar extensor lateral fibres"
        );
    }
}
