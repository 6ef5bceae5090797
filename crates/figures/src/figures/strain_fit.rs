//! The identification's fit: measured against predicted strain, one panel per structure, and
//! the cost of the particle swarm (then of the refinement) per iteration.

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::plot::hull::P2;
use crate::plot::{
    legend::{self, LegendItem, Mark},
    numbers,
    output::{self, Figure},
    palette, panels, text,
};

/// One measured strain and the model's prediction of it.
#[derive(Clone, Debug, PartialEq)]
pub struct FitPoint {
    /// The structure whose strain is measured, e.g. `extensor_medial_band`.
    pub structure: String,
    /// The loading condition, e.g. `EDC 2.9 N` (points of one condition share a colour).
    pub condition: String,
    /// Measured strain (dimensionless, 0.01 = 1 %).
    pub measured: f64,
    /// Strain the identified model predicts (dimensionless).
    pub predicted: f64,
    /// Standard deviation of the measured strain (dimensionless), drawn as a horizontal bar
    /// of +-1 SD; `None` where not known.
    pub sd: Option<f64>,
}

/// What the fit figure shows.
#[derive(Clone, Debug, PartialEq)]
pub struct StrainFit {
    /// Title, drawn large at the top (say here whether the target is synthetic).
    pub title: String,
    /// The fitted strains.
    pub points: Vec<FitPoint>,
    /// Best cost of the swarm among its initial particles, then after each iteration (the
    /// cost's own units, > 0 for the log axis; others are skipped).
    pub swarm_best_cost: Vec<f64>,
    /// Cost of the local refinement that follows the swarm: at its start (the swarm's best),
    /// then after each iteration; may be empty.
    pub refine_cost: Vec<f64>,
}

const PANEL_W: u32 = 440;
const PANEL_H: u32 = 450;
const COLS_MAX: usize = 4;

struct Plot<'a> {
    fit: &'a StrainFit,
    structures: Vec<String>,
    conditions: Vec<String>,
    cols: usize,
    legend: Vec<LegendItem>,
}

/// The marker of condition `i`: colours cycle through the palette, and each cycle has its
/// own shape (filled circle, filled square, open circle), so that up to 30 conditions stay
/// distinct (the study's: 10 per posture, in posture order).
fn condition_mark(i: usize) -> Mark {
    let col = palette::group_color(i);
    match (i / palette::PALETTE.len()) % 3 {
        0 => Mark::Dot(col),
        1 => Mark::Square(col),
        _ => Mark::Ring(col),
    }
}

/// Draws the fit figure to `STEM.svg` and `STEM.png` (see [`output::render`]).
///
/// One scatter panel per structure (in order of first appearance): x the measured, y the
/// predicted strain, both in percent over the same range, the identity line dashed, +-1 SD of
/// the measurement as a horizontal bar, points marked by condition (colour and shape), the panel's RMSE (in
/// percent strain) in its caption. A last panel shows the cost per iteration on a log axis:
/// the swarm's best cost, then the refinement continuing the x axis in another colour.
/// Non-finite values are skipped; an empty fit still renders, with notes.
pub fn draw(stem: &Path, fit: &StrainFit) -> Result<(), Box<dyn Error>> {
    let structures = panels::first_appearance(fit.points.iter().map(|p| &p.structure));
    let conditions = panels::first_appearance(fit.points.iter().map(|p| &p.condition));
    let panels = structures.len() + 1;
    let cols = panels.min(COLS_MAX);
    let rows = panels.div_ceil(cols);
    let width = (cols as u32 * PANEL_W)
        .max(900)
        .max(panels::title_width(&fit.title));
    let mut legend: Vec<LegendItem> = conditions
        .iter()
        .enumerate()
        .map(|(i, c)| LegendItem::new(condition_mark(i), c.clone()))
        .collect();
    legend.push(LegendItem::new(
        Mark::Dashed(palette::REFERENCE_GREY),
        "predicted = measured",
    ));
    if fit
        .points
        .iter()
        .any(|p| p.sd.is_some_and(|s| s.is_finite()))
    {
        legend.push(LegendItem::new(
            Mark::Line(palette::NOTE_GREY, 2),
            "measured \u{b1} 1 SD",
        ));
    }
    let height =
        panels::TITLE_HEIGHT + rows as u32 * PANEL_H + legend::legend_height(&legend, width);
    let plot = Plot {
        fit,
        structures,
        conditions,
        cols,
        legend,
    };
    output::render(stem, (width, height), &plot)
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let body = panels::draw_title(root, &self.fit.title)?;
        let (_, h) = body.dim_in_pixel();
        let legend_h = legend::legend_height(&self.legend, body.dim_in_pixel().0);
        let (grid, legend) = body.split_vertically(h.saturating_sub(legend_h));
        legend::draw_legend_strip(&legend, &self.legend)?;
        let panels = self.structures.len() + 1;
        let rows = panels.div_ceil(self.cols);
        let areas = panels::grid(&grid, rows, self.cols);
        for (s, area) in self.structures.iter().zip(areas.iter()) {
            self.scatter(area, s)?;
        }
        self.cost(&areas[self.structures.len()])?;
        Ok(())
    }
}

impl Plot<'_> {
    fn scatter<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        structure: &str,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let pts: Vec<&FitPoint> = self
            .fit
            .points
            .iter()
            .filter(|p| {
                p.structure == structure && p.measured.is_finite() && p.predicted.is_finite()
            })
            .collect();
        let caption = scatter_caption(structure, &pts);
        let area = panels::draw_caption(area, &caption, panels::Scale::ONE)?;
        let extent = panels::finite_extent(pts.iter().flat_map(|p| {
            [p.measured - sd(p), p.measured + sd(p), p.predicted].map(|v| 100.0 * v)
        }));
        // Strains are >= 0: start at 0 unless something is negative.
        let (lo, hi) = match extent {
            Some((lo, hi)) => (lo.min(0.0), hi),
            None => (0.0, 3.0),
        };
        let (lo, hi) = panels::padded(Some((lo, hi)), (0.0, 3.0), 0.06, 0.1);
        let mut chart =
            panels::chart_builder(&area, panels::Scale::ONE).build_cartesian_2d(lo..hi, lo..hi)?;
        panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
            .x_desc("measured strain (%)")
            .y_desc("predicted strain (%)")
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&|v| numbers::tick_label(*v, hi - lo))
            .y_label_formatter(&|v| numbers::tick_label(*v, hi - lo))
            .draw()?;
        chart.draw_series(std::iter::once(DashedPathElement::new(
            vec![(lo, lo), (hi, hi)],
            8,
            5,
            palette::REFERENCE_GREY.stroke_width(2),
        )))?;
        if pts.is_empty() {
            panels::draw_chart_note(chart.plotting_area(), "no data")?;
            return Ok(());
        }
        for p in &pts {
            let ci = self
                .conditions
                .iter()
                .position(|c| *c == p.condition)
                .unwrap_or(0);
            draw_point(&mut chart, p, ci)?;
        }
        Ok(())
    }

    /// The cost histories to draw, (iteration, cost): the swarm's, then the refinement's
    /// continuing its x axis; costs that are not finite and positive are left out.
    fn cost_points(&self) -> (Vec<P2>, Vec<P2>) {
        // Both histories start with the cost before their first iteration (x = 0 for the
        // swarm's initial particles); the refinement starts from the swarm's last point.
        let ns = self.fit.swarm_best_cost.len();
        let swarm: Vec<P2> = self
            .fit
            .swarm_best_cost
            .iter()
            .enumerate()
            .map(|(i, c)| (i as f64, *c))
            .filter(|(_, c)| c.is_finite() && *c > 0.0)
            .collect();
        let refine: Vec<P2> = self
            .fit
            .refine_cost
            .iter()
            .enumerate()
            .map(|(i, c)| ((ns.saturating_sub(1) + i) as f64, *c))
            .filter(|(_, c)| c.is_finite() && *c > 0.0)
            .collect();
        (swarm, refine)
    }

    fn cost<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let area = panels::draw_caption(area, "cost per iteration", panels::Scale::ONE)?;
        let ns = self.fit.swarm_best_cost.len();
        let nr = self.fit.refine_cost.len();
        let (swarm, refine) = self.cost_points();
        let n = (ns.saturating_sub(1) + nr.saturating_sub(1)).max(1) as f64;
        let (ylo, yhi) = log_range(swarm.iter().chain(&refine).map(|p| p.1));
        let mut chart = panels::chart_builder(&area, panels::Scale::ONE)
            .build_cartesian_2d(-0.5..n + 0.5, (ylo..yhi).log_scale())?;
        panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
            .x_desc("iteration (swarm, then refinement)")
            .y_desc("cost (RMSE of the strains)")
            .x_labels(8)
            .y_labels(6)
            .x_label_formatter(&|v| {
                if (v - v.round()).abs() < 1e-9 {
                    format!("{}", v.round() as i64)
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        if swarm.is_empty() && refine.is_empty() {
            panels::draw_chart_note(chart.plotting_area(), "no cost recorded")?;
            return Ok(());
        }
        for (pts, col, label) in [
            (
                &swarm,
                palette::SWARM,
                format!("swarm best ({} iterations)", ns.saturating_sub(1)),
            ),
            (
                &refine,
                palette::REFINE,
                // Its solves start from its previous ones; the RMSE in the title is the
                // identified point re-solved from the nominal solutions, which differs by
                // the solver tolerance's path dependence (~1e-7 in strain).
                format!("refinement ({} iterations)", nr.saturating_sub(1)),
            ),
        ] {
            if pts.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(3))
                });
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))?;
        }
        // The refinement starts where the swarm ended: join them.
        if let (Some(a), Some(b)) = (swarm.last(), refine.first()) {
            chart.draw_series(std::iter::once(DashedPathElement::new(
                vec![*a, *b],
                4,
                4,
                palette::REFINE.stroke_width(2),
            )))?;
        }
        chart
            // The costs fall from the upper left to the lower right.
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font(text::text(text::LEGEND_SIZE))
            .background_style(WHITE.mix(0.9))
            .border_style(palette::GRID_GREY)
            .draw()?;
        Ok(())
    }
}

/// A scatter panel's caption: the structure and the RMSE (percent strain) of its `pts`.
fn scatter_caption(structure: &str, pts: &[&FitPoint]) -> String {
    if pts.is_empty() {
        return structure.to_string();
    }
    let mse = pts
        .iter()
        .map(|p| (p.predicted - p.measured).powi(2))
        .sum::<f64>()
        / pts.len() as f64;
    let rmse = mse.sqrt();
    if rmse.is_finite() {
        format!(
            "{}  (RMSE {} %)",
            structure,
            numbers::short_number(100.0 * rmse)
        )
    } else {
        structure.to_string()
    }
}

/// The standard deviation of a point's measurement, 0 where unknown.
fn sd(p: &FitPoint) -> f64 {
    p.sd.filter(|s| s.is_finite()).map_or(0.0, f64::abs)
}

/// One point of condition `ci` in percent strain, its mark with its +-1 SD bar.
fn draw_point<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    p: &FitPoint,
    ci: usize,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let col = palette::group_color(ci);
    let (x, y) = (100.0 * p.measured, 100.0 * p.predicted);
    let s = 100.0 * sd(p);
    if s > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x - s, y), (x + s, y)],
            col.stroke_width(2),
        )))?;
        for xe in [x - s, x + s] {
            chart.draw_series(std::iter::once(
                EmptyElement::at((xe, y))
                    + PathElement::new(vec![(0, -5), (0, 5)], col.stroke_width(2)),
            ))?;
        }
    }
    match condition_mark(ci) {
        Mark::Square(_) => chart.draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + Rectangle::new([(-5, -5), (5, 5)], col.filled())
                + Rectangle::new([(-5, -5), (5, 5)], WHITE.stroke_width(1)),
        ))?,
        Mark::Ring(_) => chart.draw_series(std::iter::once(
            EmptyElement::at((x, y)) + Circle::new((0, 0), 6, col.stroke_width(2)),
        ))?,
        _ => chart.draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + Circle::new((0, 0), 6, col.filled())
                + Circle::new((0, 0), 6, WHITE.stroke_width(1)),
        ))?,
    };
    Ok(())
}

/// A log axis range (of the cost's units) covering the finite `values`, padded by 8 % of its
/// decades (at least 0.15 decade) on each side; 1e-3 to 1 without values.
fn log_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    match panels::finite_extent(values) {
        Some((lo, hi)) => {
            let (lo, hi) = (lo.log10(), hi.log10());
            let pad = (0.08 * (hi - lo)).max(0.15);
            (10f64.powf(lo - pad), 10f64.powf(hi + pad))
        }
        None => (1e-3, 1.0),
    }
}
