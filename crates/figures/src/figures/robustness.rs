//! The solver robustness study: how many Newton iterations the converged solves took and how
//! small their final residual force was, per group of solves (e.g. study ranges, wide ranges).

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::plot::{
    legend::{self, LegendItem, Mark},
    output::{self, Figure},
    palette, panels,
};

/// One group of solves: its name, the Newton iterations of each converged solve, the final
/// residual force of each converged solve (N), and how many solves failed to converge.
pub type RobustnessGroup = (String, Vec<u32>, Vec<f64>, usize);

/// What the robustness figure shows.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustnessFigure {
    /// Title at the top.
    pub title: String,
    /// The groups, e.g. `("study ranges", iterations, residuals_n, failures)`.
    pub groups: Vec<RobustnessGroup>,
}

/// The solver's convergence tolerance on the largest free-node residual force (N), drawn on
/// the residual histogram.
pub const TOLERANCE_N: f64 = 1e-6;

const WIDTH: u32 = 1500;
const PANEL_H: u32 = 560;
/// Histogram bins per decade of residual.
const BINS_PER_DECADE: f64 = 4.0;
/// Bins per decade of the iteration histogram.
const ITER_BINS_PER_DECADE: f64 = 8.0;

struct Plot<'a> {
    f: &'a RobustnessFigure,
    legend: Vec<LegendItem>,
}

/// Draws the robustness figure to `STEM.svg` and `STEM.png` (see [`output::render`]).
///
/// Two panels: the histogram of log10 of the Newton iterations, and the histogram of log10 of the final
/// residual force with the convergence tolerance marked; each group's bars side by side in
/// its colour. The legend gives each group's number of converged and failed solves (and of
/// residuals that cannot go on a log axis, which are left out). An empty figure still
/// renders, with notes.
pub fn draw(stem: &Path, f: &RobustnessFigure) -> Result<(), Box<dyn Error>> {
    let mut legend: Vec<LegendItem> = f
        .groups
        .iter()
        .enumerate()
        .map(|(i, (name, iters, res, failed))| {
            let skipped = res.iter().filter(|r| !(r.is_finite() && **r > 0.0)).count();
            let mut label = format!(
                "{name}: {} converged, {failed} failed",
                iters.len().max(res.len())
            );
            if skipped > 0 {
                label.push_str(&format!(
                    " ({skipped} residuals <= 0 or not finite, not shown)"
                ));
            }
            LegendItem::new(Mark::Bar(palette::group_color(i)), label)
        })
        .collect();
    legend.push(LegendItem::new(
        Mark::Dashed(BLACK),
        format!("convergence tolerance {TOLERANCE_N:.0e} N"),
    ));
    let height = panels::TITLE_HEIGHT + legend::legend_height(&legend, WIDTH) + PANEL_H;
    output::render(stem, (WIDTH, height), &Plot { f, legend })
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let body = panels::draw_title(root, &self.f.title)?;
        let body = legend::draw_legend_strip(&body, &self.legend)?;
        let areas = panels::grid(&body, 1, 2);
        self.iterations(&areas[0])?;
        self.residuals(&areas[1])?;
        Ok(())
    }
}

/// Draws side-by-side histogram bars: `counts[g][j]` over bin `j` = [`edge0 + j*w`,
/// `edge0 + (j+1)*w`).
fn bars<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    counts: &[Vec<u32>],
    edge0: f64,
    w: f64,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let g = counts.len().max(1) as f64;
    let inner = 0.9 * w;
    for (gi, c) in counts.iter().enumerate() {
        let col = palette::group_color(gi);
        chart.draw_series(c.iter().enumerate().filter(|(_, n)| **n > 0).map(|(j, n)| {
            let x0 = edge0 + j as f64 * w + 0.05 * w + gi as f64 * inner / g;
            Rectangle::new([(x0, 0.0), (x0 + inner / g, *n as f64)], col.filled())
        }))?;
    }
    Ok(())
}

/// Counts of each group's values (log10 of the quantity) in bins `w` wide, the first bin's
/// lower edge `w`-aligned at or below `lo`, the last holding `hi`. Values outside are
/// counted in the end bins. Returns the first edge, the number of bins and the counts of
/// each group.
fn log_histogram(logs: &[Vec<f64>], lo: f64, hi: f64, w: f64) -> (f64, usize, Vec<Vec<u32>>) {
    let edge0 = (lo / w).floor() * w;
    let nbins = (((hi - edge0) / w).floor() as usize + 1).max(1);
    let counts = logs
        .iter()
        .map(|l| {
            let mut c = vec![0u32; nbins];
            for v in l {
                let j = (((v - edge0) / w).floor().max(0.0) as usize).min(nbins - 1);
                c[j] += 1;
            }
            c
        })
        .collect();
    (edge0, nbins, counts)
}

/// A histogram's chart on `area`: x from `x.0` to `x.1` (a log10 axis, labelled by
/// `x_label` under `x_desc`), counts of solves from 0 to `ymax` labelled at whole numbers.
fn histogram_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    ymax: f64,
    x_desc: &str,
    x_label: &dyn Fn(&f64) -> String,
) -> Result<panels::Chart<'a, DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart =
        panels::chart_builder(area, panels::Scale::ONE).build_cartesian_2d(x.0..x.1, 0.0..ymax)?;
    panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
        .disable_x_mesh()
        .x_desc(x_desc)
        .y_desc("solves")
        .x_labels(12)
        .y_labels(8)
        .x_label_formatter(x_label)
        .y_label_formatter(&|v| {
            if (v - v.round()).abs() < 1e-9 {
                format!("{}", v.round() as i64)
            } else {
                String::new()
            }
        })
        .draw()?;
    Ok(chart)
}

fn max_count(counts: &[Vec<u32>]) -> f64 {
    counts.iter().flatten().copied().max().unwrap_or(0).max(1) as f64
}

impl Plot<'_> {
    fn iterations<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let area = panels::draw_caption(
            area,
            "Newton iterations of the converged solves",
            panels::Scale::ONE,
        )?;
        // On a log axis, so that the tail (a few solves of hundreds of iterations) shows
        // beside the thousands of 10-50; a solve of 0 iterations (already converged) counts
        // as 1.
        let logs: Vec<Vec<f64>> = self
            .f
            .groups
            .iter()
            .map(|g| g.1.iter().map(|&v| f64::from(v.max(1)).log10()).collect())
            .collect();
        let ext = panels::finite_extent(logs.iter().flatten().copied());
        let empty = ext.is_none();
        let (lo, hi) = ext.unwrap_or((0.0, 2.0));
        let w = 1.0 / ITER_BINS_PER_DECADE;
        let (edge0, nbins, counts) = log_histogram(&logs, lo, hi, w);
        let edge1 = edge0 + nbins as f64 * w;
        let (xlo, xhi) = (edge0.min(lo.floor()) - 0.1, edge1.max(hi.ceil()) + 0.1);
        let mut chart = histogram_chart(
            &area,
            (xlo, xhi),
            max_count(&counts) * 1.08,
            "Newton iterations (log scale)",
            &|v| {
                if (v - v.round()).abs() < 1e-9 {
                    format!("{}", 10f64.powf(v.round()) as i64)
                } else {
                    String::new()
                }
            },
        )?;
        if empty {
            panels::draw_chart_note(chart.plotting_area(), "no converged solve")?;
            return Ok(());
        }
        bars(&mut chart, &counts, edge0, w)
    }

    fn residuals<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let area = panels::draw_caption(
            area,
            "final residual force of the converged solves",
            panels::Scale::ONE,
        )?;
        let logs: Vec<Vec<f64>> = self
            .f
            .groups
            .iter()
            .map(|g| {
                g.2.iter()
                    .filter(|r| r.is_finite() && **r > 0.0)
                    .map(|r| r.log10())
                    .collect()
            })
            .collect();
        let ext = panels::finite_extent(logs.iter().flatten().copied());
        let tol = TOLERANCE_N.log10();
        let (lo, hi) = ext.unwrap_or((tol - 4.0, tol));
        let w = 1.0 / BINS_PER_DECADE;
        let (edge0, nbins, counts) = log_histogram(&logs, lo, hi, w);
        let edge1 = edge0 + nbins as f64 * w;
        let (xlo, xhi) = (edge0.min(tol) - 0.25, edge1.max(tol) + 0.25);
        let span = xhi - xlo;
        let ytop = max_count(&counts) * 1.08;
        let mut chart = histogram_chart(
            &area,
            (xlo, xhi),
            ytop,
            "largest residual force (N, log scale)",
            &|v| {
                if (v - v.round()).abs() < 1e-9 {
                    format!("1e{}", v.round() as i64)
                } else if span < 2.0 {
                    format!("{:.1e}", 10f64.powf(*v))
                } else {
                    String::new()
                }
            },
        )?;
        chart.draw_series(std::iter::once(DashedPathElement::new(
            vec![(tol, 0.0), (tol, ytop)],
            8,
            5,
            BLACK.stroke_width(2),
        )))?;
        if ext.is_none() {
            panels::draw_chart_note(chart.plotting_area(), "no residual to show")?;
            return Ok(());
        }
        bars(&mut chart, &counts, edge0, w)
    }
}
