//! The models against the published cadaver experiments: a panel per experiment, a line per
//! compared quantity (per posture), the cadaver's acceptance band as a bar with its mean as a
//! square, and each model's value as a marker (the full model a filled dot, the trivial one a
//! ring). An experiment whose quantities have several units gets one chart per unit.

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;

use crate::plot::{
    legend::{self, LegendItem, Mark},
    numbers,
    output::{self, Figure},
    palette, panels, text,
};

/// One model's value on a line.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMark {
    /// The model's name (`full`, `trivial`, ...: it picks the colour and marker).
    pub model: String,
    /// Its value, where computed (finite).
    pub value: Option<f64>,
    /// Whether the quantity applies to the model (a line of a model without the structure
    /// is marked "n/a").
    pub applies: bool,
}

/// One compared quantity (at one posture).
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Its label, e.g. `r_each [mcp0_ip0]`.
    pub label: String,
    /// The unit of the band and values (lines of one unit share a chart).
    pub unit: String,
    /// The cadaver's mean, where the paper gives one.
    pub cadaver_mean: Option<f64>,
    /// The band (none: open on that side).
    pub band: (Option<f64>, Option<f64>),
    /// Each model's value.
    pub models: Vec<ModelMark>,
}

/// One experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Its caption (name, paper, counts within band).
    pub caption: String,
    /// Its lines, in the experiment's order.
    pub lines: Vec<Line>,
}

/// The whole figure.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationFigure {
    /// Title, drawn large at the top.
    pub title: String,
    /// A panel per experiment.
    pub panels: Vec<Panel>,
}

const COLUMN_W: u32 = 900;
const LINE_H: u32 = 22;
const CHART_EXTRA: u32 = panels::X_LABEL_AREA + 2 * panels::MARGIN + 8;
const LABEL_MAX_W: u32 = 440;

/// The lines of `panel` grouped by unit, in order of first appearance.
fn unit_groups(panel: &Panel) -> Vec<(String, Vec<&Line>)> {
    let mut out: Vec<(String, Vec<&Line>)> = Vec::new();
    for l in &panel.lines {
        match out.iter_mut().find(|(u, _)| *u == l.unit) {
            Some((_, v)) => v.push(l),
            None => out.push((l.unit.clone(), vec![l])),
        }
    }
    out
}

fn panel_height(panel: &Panel) -> u32 {
    let charts: u32 = unit_groups(panel)
        .iter()
        .map(|(_, lines)| lines.len() as u32 * LINE_H + CHART_EXTRA)
        .sum();
    panels::CAPTION_HEIGHT + charts.max(80) + 10
}

/// The panels of each of the two columns (greedily, the shorter column next).
fn columns(fig: &ValidationFigure) -> [Vec<usize>; 2] {
    let mut cols: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    let mut h = [0u32; 2];
    for (i, p) in fig.panels.iter().enumerate() {
        let c = if h[0] <= h[1] { 0 } else { 1 };
        cols[c].push(i);
        h[c] += panel_height(p);
    }
    cols
}

fn legend(fig: &ValidationFigure) -> Vec<LegendItem> {
    let mut items = vec![
        LegendItem::new(
            Mark::Line(palette::MEASURED_BAND, 4),
            "cadaver acceptance band",
        ),
        LegendItem::new(Mark::Square(palette::MEASURED_MEAN), "cadaver mean"),
    ];
    let mut models: Vec<&str> = Vec::new();
    for l in fig.panels.iter().flat_map(|p| &p.lines) {
        for m in &l.models {
            if !models.contains(&m.model.as_str()) {
                models.push(&m.model);
            }
        }
    }
    for (i, m) in models.iter().enumerate() {
        let c = palette::model_color(m);
        items.push(LegendItem::new(
            if i == 0 { Mark::Dot(c) } else { Mark::Ring(c) },
            format!("{m} model"),
        ));
    }
    items
}

/// Draws the figure to `STEM.svg` and `STEM.png` (see [`output::render`]).
pub fn draw(stem: &Path, fig: &ValidationFigure) -> Result<(), Box<dyn Error>> {
    let width = (2 * COLUMN_W).max(panels::title_width(&fig.title));
    let cols = columns(fig);
    let col_h = cols
        .iter()
        .map(|c| c.iter().map(|&i| panel_height(&fig.panels[i])).sum::<u32>())
        .max()
        .unwrap_or(0)
        .max(240);
    let items = legend(fig);
    let height = panels::TITLE_HEIGHT + legend::legend_height(&items, width) + col_h;
    output::render(stem, (width, height), &Plot { fig, cols, items })
}

struct Plot<'a> {
    fig: &'a ValidationFigure,
    cols: [Vec<usize>; 2],
    items: Vec<LegendItem>,
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let body = panels::draw_title(root, &self.fig.title)?;
        let body = legend::draw_legend_strip(&body, &self.items)?;
        if self.fig.panels.is_empty() {
            return panels::draw_note(&body, "no experiment");
        }
        for (col, area) in self.cols.iter().zip(panels::grid(&body, 1, 2)) {
            let heights = col.iter().map(|&i| panel_height(&self.fig.panels[i]));
            for (&i, this) in col.iter().zip(panels::column(&area, heights)) {
                draw_panel(&this, &self.fig.panels[i])?;
            }
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let caption = text::fit(&panel.caption, w - 20, &text::text(text::CAPTION_SIZE));
    let mut rest = panels::draw_caption(area, &caption, panels::Scale::ONE)?;
    let groups = unit_groups(panel);
    if groups.is_empty() {
        return panels::draw_note(&rest, "no quantity");
    }
    for (unit, lines) in groups {
        let h = lines.len() as u32 * LINE_H + CHART_EXTRA;
        let (chart_area, below) = rest.split_vertically(h);
        draw_chart(&chart_area, &unit, &lines)?;
        rest = below;
    }
    Ok(())
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    unit: &str,
    lines: &[&Line],
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let tick = text::text(text::TICK_SIZE);
    let labels = line_labels(lines, &tick);
    let label_w = labels
        .iter()
        .map(|s| text::text_size(s, &tick).0)
        .max()
        .unwrap_or(0)
        + 16;
    let finite = lines.iter().flat_map(|l| {
        [l.band.0, l.band.1, l.cadaver_mean]
            .into_iter()
            .flatten()
            .chain(l.models.iter().filter_map(|m| m.value))
    });
    // A chart whose values all coincide (a band [1, 1] and its value) spans a tenth of their
    // size about them.
    let extent = panels::finite_extent(finite);
    let size = extent.map_or(1.0, |(a, b)| a.abs().max(b.abs()).max(1e-3));
    let (lo, hi) = panels::padded(extent, (0.0, 1.0), 0.06, 0.1 * size);
    let n = lines.len() as i32;
    let mut chart = panels::chart_builder(area, panels::Scale::ONE)
        .y_label_area_size(label_w)
        .build_cartesian_2d(lo..hi, (0..n).into_segmented())?;
    let label_of = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(k) if *k >= 0 && *k < n => labels[(n - 1 - k) as usize].clone(),
        _ => String::new(),
    };
    panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
        .x_desc(if unit == "1" {
            "value (dimensionless)".to_string()
        } else {
            format!("value ({unit})")
        })
        .x_labels(8)
        .y_labels(lines.len().max(1))
        .x_label_formatter(&|v| numbers::tick_label(*v, hi - lo))
        .y_label_formatter(&label_of)
        .draw()?;
    if lo < 0.0 && hi > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, SegmentValue::Exact(0)), (0.0, SegmentValue::Last)],
            palette::REFERENCE_GREY.stroke_width(1),
        )))?;
    }
    // Line i from the top is segment n - 1 - i.
    for (i, l) in lines.iter().enumerate() {
        draw_line(&mut chart, l, n - 1 - i as i32, (lo, hi))?;
    }
    Ok(())
}

/// The labels of `lines` for the y axis, each naming the models it does not apply to and cut
/// to fit [`LABEL_MAX_W`] in `tick`.
fn line_labels(lines: &[&Line], tick: &TextStyle) -> Vec<String> {
    lines
        .iter()
        .map(|l| {
            let na: Vec<&str> = l
                .models
                .iter()
                .filter(|m| !m.applies)
                .map(|m| m.model.as_str())
                .collect();
            let s = if na.is_empty() {
                l.label.clone()
            } else if na.len() == l.models.len() {
                format!("{} (n/a)", l.label)
            } else {
                format!("{} (n/a: {})", l.label, na.join(", "))
            };
            text::fit(&s, LABEL_MAX_W, tick)
        })
        .collect()
}

/// A chart of one unit's values on x and its lines as segments on y.
type LineChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordi32>,
    >,
>;

/// One line, in segment `k` of the y axis: the cadaver's band (an open end reaching the
/// chart's x range `lo`..`hi`) with its end ticks, its mean, and each model's value.
fn draw_line<DB: DrawingBackend>(
    chart: &mut LineChart<'_, DB>,
    l: &Line,
    k: i32,
    (lo, hi): (f64, f64),
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let y = || SegmentValue::CenterOf(k);
    let (a, b) = (l.band.0.unwrap_or(lo), l.band.1.unwrap_or(hi));
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(a, y()), (b, y())],
        palette::MEASURED_BAND.stroke_width(4),
    )))?;
    for end in [l.band.0, l.band.1].into_iter().flatten() {
        chart.draw_series(std::iter::once(
            EmptyElement::at((end, y()))
                + PathElement::new(
                    vec![(0, -7), (0, 7)],
                    palette::MEASURED_BAND.stroke_width(2),
                ),
        ))?;
    }
    if let Some(m) = l.cadaver_mean {
        chart.draw_series(std::iter::once(
            EmptyElement::at((m, y()))
                + Rectangle::new([(-4, -4), (4, 4)], palette::MEASURED_MEAN.filled()),
        ))?;
    }
    for (k, mark) in l.models.iter().enumerate() {
        let Some(v) = mark.value else { continue };
        let c = palette::model_color(&mark.model);
        if k == 0 {
            chart.draw_series(std::iter::once(
                EmptyElement::at((v, y()))
                    + Circle::new((0, 0), 5, c.filled())
                    + Circle::new((0, 0), 5, WHITE.stroke_width(1)),
            ))?;
        } else {
            chart.draw_series(std::iter::once(
                EmptyElement::at((v, y())) + Circle::new((0, 0), 8, c.stroke_width(2)),
            ))?;
        }
    }
    Ok(())
}
