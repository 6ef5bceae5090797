//! The Monte Carlo fibre forces (like the study's figure): per posture, every fibre's median
//! force over the parameter sets with its 5th-95th percentile range, for each load; then the
//! four bundles' mean forces per posture.

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{
    legend::{self, LegendItem, Mark},
    numbers,
    output::{self, Figure},
    palette, panels, text,
};

/// One fibre's force over the parameter sets, in one posture under one load.
#[derive(Clone, Debug, PartialEq)]
pub struct FiberStat {
    /// Posture name (`extension`, `mid-flexion`, `flexion`).
    pub posture: String,
    /// Load of each muscle (N).
    pub load_n: f64,
    /// The fibre's bundle, e.g. `ulnar_interosseous_medial_fibers`.
    pub structure: String,
    /// The fibre's number in its bundle (1, 2, ...).
    pub fiber: u32,
    /// 5th percentile of the fibre's force over the parameter sets (N).
    pub p05_n: f64,
    /// Median of the fibre's force over the parameter sets (N).
    pub median_n: f64,
    /// 95th percentile of the fibre's force over the parameter sets (N).
    pub p95_n: f64,
}

/// One bundle's mean fibre force over the parameter sets, in one posture under one load.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleStat {
    /// Posture name.
    pub posture: String,
    /// Load of each muscle (N).
    pub load_n: f64,
    /// The bundle, e.g. `radial_extensor_lateral_fibers`.
    pub bundle: String,
    /// 5th percentile over the sets of the bundle's mean fibre force (N).
    pub p05_n: f64,
    /// Median over the sets of the bundle's mean fibre force (N).
    pub mean_n: f64,
    /// 95th percentile over the sets of the bundle's mean fibre force (N).
    pub p95_n: f64,
}

/// What the fibre-force figure shows.
#[derive(Clone, Debug, PartialEq)]
pub struct FiberFigure {
    /// Title at the top.
    pub title: String,
    /// Postures, one panel each, in this order (empty: those of the data, in order of first
    /// appearance).
    pub postures: Vec<String>,
    /// Loads (N), first drawn light, last dark (empty: those of the data, ascending).
    pub loads_n: Vec<f64>,
    /// The bundles along x, in this order: `ulnar_interosseous_medial_fibers`,
    /// `radial_interosseous_medial_fibers`, `ulnar_extensor_lateral_fibers`,
    /// `radial_extensor_lateral_fibers` (structures of the data not listed follow, grey).
    pub bundles: Vec<String>,
    /// Per-fibre statistics.
    pub fibers: Vec<FiberStat>,
    /// Per-bundle statistics of the mean force.
    pub bundle_means: Vec<BundleStat>,
}

const WIDTH: u32 = 1600;
const PANEL_H: u32 = 520;
const COLS: usize = 2;
/// Distance (x units, one unit per fibre) between the two loads' markers of one fibre.
const LOAD_OFFSET: f64 = 0.3;
/// Extra x gap between two bundles (x units).
const BUNDLE_GAP: f64 = 1.0;

/// A fibre's place on the x axis: (bundle index, fibre number, x).
type Slot = (usize, u32, f64);
/// A bundle's stretch of the x axis: (bundle index, first x, last x).
type Group = (usize, f64, f64);

/// The x layout: one slot per (bundle, fibre number), bundles separated by a gap.
struct Layout {
    postures: Vec<String>,
    loads: Vec<f64>,
    bundles: Vec<String>,
    slots: Vec<Slot>,
    groups: Vec<Group>,
    legend: Vec<LegendItem>,
}

impl Layout {
    fn of(fig: &FiberFigure) -> Self {
        let postures = if fig.postures.is_empty() {
            panels::first_appearance(
                fig.fibers
                    .iter()
                    .map(|f| &f.posture)
                    .chain(fig.bundle_means.iter().map(|b| &b.posture)),
            )
        } else {
            fig.postures.clone()
        };
        let loads = numbers::figure_loads(
            &fig.loads_n,
            fig.fibers
                .iter()
                .map(|f| f.load_n)
                .chain(fig.bundle_means.iter().map(|b| b.load_n)),
        );
        let mut bundles = fig.bundles.clone();
        for s in fig
            .fibers
            .iter()
            .map(|f| &f.structure)
            .chain(fig.bundle_means.iter().map(|b| &b.bundle))
        {
            if !bundles.contains(s) {
                bundles.push(s.clone());
            }
        }
        let (slots, groups) = x_slots(fig, &bundles);
        let legend = legend_items(&bundles, &loads);
        Self {
            postures,
            loads,
            bundles,
            slots,
            groups,
            legend,
        }
    }

    fn load_index(&self, load: f64) -> Option<usize> {
        self.loads.iter().position(|l| numbers::same_load(*l, load))
    }

    fn load_dx(&self, li: usize) -> f64 {
        (li as f64 - (self.loads.len() as f64 - 1.0) / 2.0) * LOAD_OFFSET
    }
}

/// The x slot of each (bundle index, fibre number) of the data, one unit apart, bundles
/// [`BUNDLE_GAP`] apart, and each bundle's first and last x.
fn x_slots(fig: &FiberFigure, bundles: &[String]) -> (Vec<Slot>, Vec<Group>) {
    let mut slots = Vec::new();
    let mut groups = Vec::new();
    let mut x = 0.0;
    for (bi, b) in bundles.iter().enumerate() {
        let mut numbers: Vec<u32> = fig
            .fibers
            .iter()
            .filter(|f| &f.structure == b)
            .map(|f| f.fiber)
            .collect();
        numbers.sort_unstable();
        numbers.dedup();
        if numbers.is_empty() {
            continue;
        }
        let first = x;
        for n in numbers {
            slots.push((bi, n, x));
            x += 1.0;
        }
        groups.push((bi, first, x - 1.0));
        x += BUNDLE_GAP;
    }
    (slots, groups)
}

/// The legend: a whisker per bundle in its colour, a marker per load, and what marker and
/// bar mean.
fn legend_items(bundles: &[String], loads: &[f64]) -> Vec<LegendItem> {
    let mut legend: Vec<LegendItem> = bundles
        .iter()
        .map(|b| {
            LegendItem::new(
                Mark::Whisker(palette::bundle_color(b)),
                text::structure_label(b),
            )
        })
        .collect();
    let grey = palette::REFERENCE_GREY;
    for (i, l) in loads.iter().enumerate() {
        let c = palette::load_shade(grey, i, loads.len());
        let mark = if i % 2 == 0 {
            Mark::Dot(c)
        } else {
            Mark::Square(c)
        };
        let shade = match (i, loads.len()) {
            (_, 1) => "",
            (0, _) => " (light)",
            (i, n) if i + 1 == n => " (dark)",
            _ => "",
        };
        legend.push(LegendItem::new(
            mark,
            format!("{} per muscle{shade}", numbers::load_label(*l)),
        ));
    }
    legend.push(LegendItem::new(
        Mark::None,
        "marker: median over parameter sets; bar: 5th\u{2013}95th percentile",
    ));
    legend
}

struct Plot<'a> {
    fig: &'a FiberFigure,
    layout: Layout,
}

/// Draws the fibre-force figure to `STEM.svg` and `STEM.png` (see [`output::render`]),
/// 1600 px wide.
///
/// One panel per posture: along x the fibres grouped by bundle, each fibre's median force (N)
/// as a marker with a 5th-95th percentile bar, the loads side by side (light circle for the
/// first load, dark square for the second), in the bundle's colour (interosseous medial
/// fibres red, extensor lateral fibres blue, ulnar lighter than radial); the posture panels
/// share their y range. A last panel shows each bundle's mean force per posture in the same
/// way. Non-finite values are skipped; an empty figure still renders, with notes.
pub fn draw(stem: &Path, fig: &FiberFigure) -> Result<(), Box<dyn Error>> {
    let layout = Layout::of(fig);
    let panels = layout.postures.len() + 1;
    let rows = panels.div_ceil(COLS);
    let height =
        panels::TITLE_HEIGHT + legend::legend_height(&layout.legend, WIDTH) + rows as u32 * PANEL_H;
    output::render(stem, (WIDTH, height), &Plot { fig, layout })
}

fn two_lines(label: &str) -> (String, String) {
    let words: Vec<&str> = label.split(' ').collect();
    if words.len() < 3 {
        return (label.to_string(), String::new());
    }
    let k = words.len() / 2;
    (words[..k].join(" "), words[k..].join(" "))
}

/// A force axis range (N) from 0 (or below, for a negative value) to above the largest of
/// the finite `values`; 0 to `empty_hi` without values.
fn force_range(values: impl IntoIterator<Item = f64>, empty_hi: f64) -> (f64, f64) {
    let (lo, hi) = match panels::finite_extent(values) {
        Some((lo, hi)) => (lo.min(0.0), hi.max(0.0)),
        None => (0.0, empty_hi),
    };
    let span = (hi - lo).max(1e-3);
    (
        if lo < 0.0 { lo - 0.05 * span } else { 0.0 },
        hi + 0.06 * span,
    )
}

/// A dashed vertical line at `x` across the force range, between two groups.
fn separator<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    x: f64,
    (ylo, yhi): (f64, f64),
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    chart.draw_series(std::iter::once(DashedPathElement::new(
        vec![(x, ylo), (x, yhi)],
        6,
        4,
        palette::REFERENCE_GREY.mix(0.6).stroke_width(1),
    )))?;
    Ok(())
}

/// Draws a median marker with its percentile bar at x, in load `li`'s shade of `base`.
fn whisker<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    x: f64,
    (p05, median, p95): (f64, f64, f64),
    base: RGBColor,
    li: usize,
    nl: usize,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let c = palette::load_shade(base, li, nl);
    let edge = palette::darken(base, 0.25);
    if p05.is_finite() && p95.is_finite() {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, p05), (x, p95)],
            c.stroke_width(2),
        )))?;
        for y in [p05, p95] {
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(-4, 0), (4, 0)], c.stroke_width(2)),
            ))?;
        }
    }
    if median.is_finite() {
        if li.is_multiple_of(2) {
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, median))
                    + Circle::new((0, 0), 5, c.filled())
                    + Circle::new((0, 0), 5, edge.stroke_width(1)),
            ))?;
        } else {
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, median))
                    + Rectangle::new([(-5, -5), (5, 5)], c.filled())
                    + Rectangle::new([(-5, -5), (5, 5)], edge.stroke_width(1)),
            ))?;
        }
    }
    Ok(())
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let body = panels::draw_title(root, &self.fig.title)?;
        let body = legend::draw_legend_strip(&body, &self.layout.legend)?;
        let panels = self.layout.postures.len() + 1;
        let rows = panels.div_ceil(COLS);
        let areas = panels::grid(&body, rows, COLS);
        // The posture panels share one force range.
        let y_range = self.fiber_range();
        for (p, area) in self.layout.postures.iter().zip(areas.iter()) {
            self.posture_panel(area, p, y_range)?;
        }
        self.means_panel(&areas[self.layout.postures.len()])?;
        Ok(())
    }
}

impl Plot<'_> {
    /// The force range (N) shared by the posture panels.
    fn fiber_range(&self) -> (f64, f64) {
        force_range(
            self.fig
                .fibers
                .iter()
                .flat_map(|f| [f.p05_n, f.median_n, f.p95_n]),
            0.6,
        )
    }

    fn posture_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        posture: &str,
        (ylo, yhi): (f64, f64),
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let l = &self.layout;
        let area = panels::draw_caption(
            area,
            &format!("fibre forces: {posture}"),
            panels::Scale::ONE,
        )?;
        let xmax = l.slots.last().map_or(1.0, |s| s.2);
        let mut chart = panels::chart_builder(&area, panels::Scale::ONE)
            .x_label_area_size(80)
            .build_cartesian_2d(-0.7..xmax + 0.7, ylo..yhi)?;
        panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("fibre force (N)")
            .y_labels(8)
            .y_label_formatter(&|v| numbers::tick_label(*v, yhi - ylo))
            .draw()?;
        let fibers: Vec<&FiberStat> = self
            .fig
            .fibers
            .iter()
            .filter(|f| f.posture == posture)
            .collect();
        if fibers.is_empty() {
            panels::draw_chart_note(chart.plotting_area(), "no fibre forces")?;
        }
        self.bundle_axis(&mut chart, (ylo, yhi))?;
        for f in fibers {
            let Some(li) = l.load_index(f.load_n) else {
                continue;
            };
            let Some(&(bi, _, x)) = l
                .slots
                .iter()
                .find(|(bi, n, _)| l.bundles[*bi] == f.structure && *n == f.fiber)
            else {
                continue;
            };
            whisker(
                &mut chart,
                x + l.load_dx(li),
                (f.p05_n, f.median_n, f.p95_n),
                palette::bundle_color(&l.bundles[bi]),
                li,
                l.loads.len(),
            )?;
        }
        Ok(())
    }

    /// Under the x axis: each fibre's number and each bundle's name, in the bundle's colour;
    /// dashed lines between the bundles.
    fn bundle_axis<DB: DrawingBackend>(
        &self,
        chart: &mut panels::Chart<'_, DB>,
        (ylo, yhi): (f64, f64),
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let l = &self.layout;
        for w in l.groups.windows(2) {
            let x = 0.5 * (w[0].2 + w[1].1);
            separator(chart, x, (ylo, yhi))?;
        }
        let tick = text::text(text::TICK_SIZE).pos(Pos::new(HPos::Center, VPos::Top));
        for &(bi, n, x) in &l.slots {
            let col = palette::darken(palette::bundle_color(&l.bundles[bi]), 0.15);
            chart.draw_series(std::iter::once(
                EmptyElement::at((x, ylo)) + Text::new(n.to_string(), (0, 6), tick.color(&col)),
            ))?;
        }
        let group_style = text::text(text::LEGEND_SIZE).pos(Pos::new(HPos::Center, VPos::Top));
        for &(bi, x0, x1) in &l.groups {
            let col = palette::darken(palette::bundle_color(&l.bundles[bi]), 0.15);
            let (a, b) = two_lines(&text::structure_label(&l.bundles[bi]));
            let gs = group_style.color(&col);
            chart.draw_series(std::iter::once(
                EmptyElement::at((0.5 * (x0 + x1), ylo))
                    + Text::new(a, (0, 28), gs.clone())
                    + Text::new(b, (0, 48), gs.clone()),
            ))?;
        }
        Ok(())
    }

    fn means_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let l = &self.layout;
        let area = panels::draw_caption(
            area,
            "bundle mean force (median over sets, 5th\u{2013}95th percentile)",
            panels::Scale::ONE,
        )?;
        let np = l.postures.len().max(1);
        let (ylo, yhi) = force_range(
            self.fig
                .bundle_means
                .iter()
                .flat_map(|b| [b.p05_n, b.mean_n, b.p95_n]),
            0.5,
        );
        let mut chart = panels::chart_builder(&area, panels::Scale::ONE)
            .x_label_area_size(80)
            .build_cartesian_2d(-0.5..np as f64 - 0.5, ylo..yhi)?;
        panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("mean fibre force of the bundle (N)")
            .y_labels(8)
            .y_label_formatter(&|v| numbers::tick_label(*v, yhi - ylo))
            .draw()?;
        let posture_style =
            text::text(text::CAPTION_SIZE - 2).pos(Pos::new(HPos::Center, VPos::Top));
        for (pi, p) in l.postures.iter().enumerate() {
            chart.draw_series(std::iter::once(
                EmptyElement::at((pi as f64, ylo))
                    + Text::new(p.clone(), (0, 10), posture_style.clone()),
            ))?;
        }
        for pi in 1..np {
            let x = pi as f64 - 0.5;
            separator(&mut chart, x, (ylo, yhi))?;
        }
        if self.fig.bundle_means.is_empty() {
            panels::draw_chart_note(chart.plotting_area(), "no bundle means")?;
            return Ok(());
        }
        // The bundles drawn: those with data, in the layout's order.
        let shown: Vec<usize> = (0..l.bundles.len())
            .filter(|&bi| {
                self.fig
                    .bundle_means
                    .iter()
                    .any(|b| b.bundle == l.bundles[bi])
            })
            .collect();
        let nb = shown.len().max(1) as f64;
        let step = 0.8 / nb;
        for b in &self.fig.bundle_means {
            let (Some(pi), Some(li), Some(k)) = (
                l.postures.iter().position(|p| *p == b.posture),
                l.load_index(b.load_n),
                shown.iter().position(|&bi| l.bundles[bi] == b.bundle),
            ) else {
                continue;
            };
            let x = pi as f64 + (k as f64 - (nb - 1.0) / 2.0) * step + l.load_dx(li) * step * 0.8;
            whisker(
                &mut chart,
                x,
                (b.p05_n, b.mean_n, b.p95_n),
                palette::bundle_color(&b.bundle),
                li,
                l.loads.len(),
            )?;
        }
        Ok(())
    }
}
