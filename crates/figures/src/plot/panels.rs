//! The one panel layout of the figures and the model pictures: a heading (title, optional
//! subtitle lines), then a grid of panels, each with its caption above a chart whose margins,
//! label areas, fonts and grid lines are the same everywhere.
//!
//! Every size is in pixels at [`Scale::ONE`]; the model pictures draw at a [`Scale`] that
//! follows their width, the study figures at [`Scale::ONE`].

use std::error::Error;

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::palette::{GRID_GREY, NOTE_GREY};
use super::text::{
    CAPTION_SIZE, LABEL_SIZE, LEGEND_SIZE, NOTE_SIZE, TICK_SIZE, TITLE_SIZE, bold, text, text_size,
};

/// Height of the strip holding a figure's title (px).
pub(crate) const TITLE_HEIGHT: u32 = 56;
/// Height of one subtitle line under the title (px).
pub(crate) const SUBTITLE_LINE_HEIGHT: u32 = 24;
/// Height of the strip holding a panel's caption (px).
pub(crate) const CAPTION_HEIGHT: u32 = 32;
/// Margin around a chart's plotting area (px).
pub(crate) const MARGIN: u32 = 14;
/// Space for the x tick labels and the x axis description (px).
pub(crate) const X_LABEL_AREA: u32 = 52;
/// Space for the y tick labels and the y axis description (px).
pub(crate) const Y_LABEL_AREA: u32 = 72;

/// A chart with a continuous x and y axis, each in its quantity's units.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// How much larger than at its natural size a picture is drawn: every length and font size
/// of this module is multiplied by it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale(pub f64);

impl Scale {
    /// The natural size.
    pub const ONE: Scale = Scale(1.0);

    /// `v` px at natural size, scaled and rounded (px).
    pub fn px(self, v: f64) -> i32 {
        (v * self.0).round() as i32
    }

    /// `v` px at natural size, scaled and rounded (px, unsigned).
    pub fn size(self, v: u32) -> u32 {
        (v as f64 * self.0).round().max(0.0) as u32
    }

    /// A line `w` px wide at natural size, scaled and at least 1 px.
    pub fn line(self, w: f64) -> u32 {
        ((w * self.0).round() as u32).max(1)
    }

    /// A font size `v` px at natural size, scaled (px).
    pub fn font(self, v: u32) -> f64 {
        v as f64 * self.0
    }
}

/// The height (px) of a heading with `lines` subtitle lines.
pub(crate) fn heading_height(lines: usize, s: Scale) -> u32 {
    let sub = if lines == 0 {
        0
    } else {
        lines as u32 * SUBTITLE_LINE_HEIGHT + 4
    };
    s.size(TITLE_HEIGHT + sub)
}

/// Draws `title` in bold, centred at the top of `area`, with `subtitle` lines in grey under
/// it, and returns the area below. The title's font is [`TITLE_SIZE`], smaller (down to 16
/// px) if the title would not fit the width.
pub(crate) fn draw_heading<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &[String],
    s: Scale,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (top, rest) = area.split_vertically(heading_height(subtitle.len(), s));
    let (w, _) = top.dim_in_pixel();
    let mut size = TITLE_SIZE;
    while size > 16 && text_size(title, &bold(s.font(size))).0 + s.size(40) > w {
        size -= 1;
    }
    let centred = Pos::new(HPos::Center, VPos::Center);
    top.draw_text(
        title,
        &bold(s.font(size)).pos(centred),
        (w as i32 / 2, s.px(TITLE_HEIGHT as f64 / 2.0 + 2.0)),
    )?;
    let line_style = text(s.font(LEGEND_SIZE)).color(&NOTE_GREY).pos(centred);
    for (i, line) in subtitle.iter().enumerate() {
        let y = TITLE_HEIGHT + SUBTITLE_LINE_HEIGHT * i as u32 + SUBTITLE_LINE_HEIGHT / 2;
        top.draw_text(line, &line_style, (w as i32 / 2, s.px(y as f64)))?;
    }
    Ok(rest)
}

/// Draws `title` as a heading without subtitle at natural size (see [`draw_heading`]) and
/// returns the area below it.
pub(crate) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    draw_heading(area, title, &[], Scale::ONE)
}

/// The width (px) a figure needs for `title` at [`TITLE_SIZE`] with margins.
pub(crate) fn title_width(title: &str) -> u32 {
    text_size(title, &bold(TITLE_SIZE)).0 + 60
}

/// The panels of a grid of `rows` x `cols` equal cells filling `area`, row by row.
pub(crate) fn grid<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: usize,
    cols: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    area.split_evenly((rows.max(1), cols.max(1)))
}

/// The panels of a column of `heights` (px) from the top of `area`.
pub fn column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heights: impl IntoIterator<Item = u32>,
) -> Vec<DrawingArea<DB, Shift>> {
    let mut rest = area.clone();
    let mut out = Vec::new();
    for h in heights {
        let (this, below) = rest.split_vertically(h);
        out.push(this);
        rest = below;
    }
    out
}

/// Draws a panel's `caption` centred at the top of `area` and returns the area below it.
pub(crate) fn draw_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    s: Scale,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (top, rest) = area.split_vertically(s.size(CAPTION_HEIGHT));
    let (w, h) = top.dim_in_pixel();
    top.draw_text(
        caption,
        &text(s.font(CAPTION_SIZE)).pos(Pos::new(HPos::Center, VPos::Center)),
        (w as i32 / 2, h as i32 / 2 + s.px(2.0)),
    )?;
    Ok(rest)
}

/// A chart builder on a panel's `area` with the shared margin and label areas; a caller may
/// change a label area before building.
pub(crate) fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    s: Scale,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(s.size(MARGIN))
        .x_label_area_size(s.size(X_LABEL_AREA))
        .y_label_area_size(s.size(Y_LABEL_AREA));
    b
}

/// Gives a chart's mesh the shared look: tick labels at [`TICK_SIZE`], axis descriptions at
/// [`LABEL_SIZE`], light grey grid lines at the labelled ticks and none between.
pub(crate) fn axes<'m, 'a, 'b, X, Y, XT, YT, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    s: Scale,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = XT> + ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + ValueFormatter<YT>,
    DB: DrawingBackend,
{
    mesh.label_style(text(s.font(TICK_SIZE)))
        .axis_desc_style(text(s.font(LABEL_SIZE)))
        .bold_line_style(GRID_GREY)
        .light_line_style(WHITE)
}

/// Writes `note` in grey in the middle of `area` (e.g. "no data").
pub(crate) fn draw_note<DB: DrawingBackend>(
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
pub(crate) fn draw_chart_note<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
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

/// The distinct `names` in order of first appearance (the order of a figure's panels,
/// rows or legend entries when none is given).
pub(crate) fn first_appearance<'a>(names: impl IntoIterator<Item = &'a String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.contains(n) {
            out.push(n.clone());
        }
    }
    out
}

/// The smallest and largest finite values of `values`, or `None` if there are none.
pub(crate) fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_keep_the_order_they_first_appear_in() {
        let names: Vec<String> = ["b", "a", "b", "c", "a"].map(String::from).to_vec();
        assert_eq!(first_appearance(&names), ["b", "a", "c"]);
    }

    #[test]
    fn ranges_cover_the_finite_values() {
        assert_eq!(
            finite_extent([f64::NAN, 1.0, -2.0, f64::INFINITY]),
            Some((-2.0, 1.0))
        );
        assert_eq!(finite_extent([f64::NAN]), None);
        // A single value 1 grown to the minimum span 0.5 about itself.
        let (lo, hi) = padded(Some((1.0, 1.0)), (0.0, 1.0), 0.1, 0.5);
        assert!((lo - 0.75).abs() < 1e-12 && (hi - 1.25).abs() < 1e-12);
    }

    #[test]
    fn scaled_sizes_round_and_lines_stay_visible() {
        let half = Scale(0.5);
        assert_eq!(half.px(15.0), 8);
        assert_eq!(half.size(MARGIN), 7);
        assert_eq!(half.line(1.0), 1);
        assert_eq!(Scale(0.2).line(1.5), 1);
        assert_eq!(Scale::ONE.font(CAPTION_SIZE), 21.0);
        assert_eq!(heading_height(0, Scale::ONE), TITLE_HEIGHT);
        assert_eq!(heading_height(2, Scale::ONE), TITLE_HEIGHT + 52);
    }
}
