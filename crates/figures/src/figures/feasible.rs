//! The feasible force sets: for each posture (rows) and model (columns), the convex hull of the
//! 16 muscle patterns' forces for each load, with the full-loading point.
//!
//! Used twice: tendon forces (x medial tendon force, y terminal tendon force, N) and fingertip
//! forces in the sagittal plane (x distal, y dorsal, N; with the distal phalanx drawn).

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{
    legend::{self, LegendItem, Mark},
    numbers,
    output::{self, Figure},
    palette, panels, text,
};

/// One feasible set: one model, posture and load.
#[derive(Clone, Debug, PartialEq)]
pub struct FeasibleSet {
    /// Model name: `full` or `trivial`.
    pub model: String,
    /// Posture name.
    pub posture: String,
    /// Load of each active muscle (N).
    pub load_n: f64,
    /// The force (N, in the figure's x and y) of each of the 16 muscle patterns.
    pub points: Vec<[f64; 2]>,
    /// The convex hull's vertices (N), counter-clockwise.
    pub hull: Vec<[f64; 2]>,
    /// The force (N) with all four muscles at the load.
    pub full_loading: [f64; 2],
}

/// What a feasible-set figure shows.
#[derive(Clone, Debug, PartialEq)]
pub struct FeasibleFigure {
    /// Title at the top.
    pub title: String,
    /// Description of x, with unit, e.g. `medial tendon force (N)`.
    pub x_label: String,
    /// Description of y, with unit, e.g. `terminal tendon force (N)`.
    pub y_label: String,
    /// The sets.
    pub sets: Vec<FeasibleSet>,
    /// Postures, one row each (empty: those of the sets, in order of first appearance).
    pub postures: Vec<String>,
    /// Models, one column each (empty: those of the sets, in order of first appearance).
    pub models: Vec<String>,
    /// Loads (N), first drawn light, last dark (empty: those of the sets, ascending).
    pub loads_n: Vec<f64>,
    /// For the fingertip figure: per posture, the unit vector (x, y) of the distal phalanx's
    /// long axis in the sagittal plane, drawn from the origin as "P3". Empty for the tendon
    /// figure. When given, x and y get the same scale (N per pixel) so angles are true.
    pub orientation: Vec<(String, [f64; 2])>,
}

const PANEL_W: u32 = 580;
const PANEL_H: u32 = 480;

struct Plot<'a> {
    fig: &'a FeasibleFigure,
    postures: Vec<String>,
    models: Vec<String>,
    loads: Vec<f64>,
    legend: Vec<LegendItem>,
}

fn finite(p: &[f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// Draws a feasible-set figure to `STEM.svg` and `STEM.png` (see [`output::render`]).
///
/// A grid of panels, one row per posture and one column per model, all with the same axis
/// ranges. In each panel, for each load: the hull filled translucent (light for the first
/// load, dark for the last, in the model's colour) with its outline, the patterns' points as
/// dots, the full-loading point circled; the origin marked with a cross; where
/// `orientation` gives the posture's distal phalanx, a thick grey segment "P3" from the
/// origin, a third of the axis range long. Non-finite points are skipped; an empty figure
/// still renders, with notes.
pub fn draw(stem: &Path, fig: &FeasibleFigure) -> Result<(), Box<dyn Error>> {
    let postures = if fig.postures.is_empty() {
        panels::first_appearance(fig.sets.iter().map(|s| &s.posture))
    } else {
        fig.postures.clone()
    };
    let models = if fig.models.is_empty() {
        panels::first_appearance(fig.sets.iter().map(|s| &s.model))
    } else {
        fig.models.clone()
    };
    let loads = numbers::figure_loads(&fig.loads_n, fig.sets.iter().map(|s| s.load_n));
    let mut legend = Vec::new();
    for m in &models {
        for (i, l) in loads.iter().enumerate() {
            legend.push(LegendItem::new(
                Mark::Area(palette::load_shade(palette::model_color(m), i, loads.len())),
                format!("{m}, {}", numbers::load_label(*l)),
            ));
        }
    }
    legend.push(LegendItem::new(
        Mark::Dot(palette::NOTE_GREY),
        "muscle patterns (each muscle off or at the load)",
    ));
    legend.push(LegendItem::new(
        Mark::Ring(palette::NOTE_GREY),
        "full loading (all four muscles)",
    ));
    legend.push(LegendItem::new(Mark::Cross(BLACK), "origin"));
    if !fig.orientation.is_empty() {
        legend.push(LegendItem::new(
            Mark::Line(palette::BONE_LINE, 7),
            "P3: distal phalanx axis",
        ));
    }
    let cols = models.len().max(1);
    let rows = postures.len().max(1);
    let width = (cols as u32 * PANEL_W)
        .max(1000)
        .max(panels::title_width(&fig.title));
    let height =
        panels::TITLE_HEIGHT + legend::legend_height(&legend, width) + rows as u32 * PANEL_H;
    let plot = Plot {
        fig,
        postures,
        models,
        loads,
        legend,
    };
    output::render(stem, (width, height), &plot)
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let body = panels::draw_title(root, &self.fig.title)?;
        let body = legend::draw_legend_strip(&body, &self.legend)?;
        let cols = self.models.len().max(1);
        let rows = self.postures.len().max(1);
        let areas = panels::grid(&body, rows, cols);
        if self.postures.is_empty() || self.models.is_empty() {
            panels::draw_note(&body, "no feasible sets")?;
            return Ok(());
        }
        let (w, h) = areas[0].dim_in_pixel();
        let plot_px = (
            w.saturating_sub(2 * panels::MARGIN + panels::Y_LABEL_AREA)
                .max(1),
            h.saturating_sub(panels::CAPTION_HEIGHT + 2 * panels::MARGIN + panels::X_LABEL_AREA)
                .max(1),
        );
        let (xr, yr, p3_len) = self.ranges(plot_px);
        for (r, posture) in self.postures.iter().enumerate() {
            for (c, model) in self.models.iter().enumerate() {
                self.panel(&areas[r * cols + c], posture, model, xr, yr, p3_len)?;
            }
        }
        Ok(())
    }
}

impl Plot<'_> {
    fn shown(&self, s: &FeasibleSet) -> bool {
        self.postures.contains(&s.posture)
            && self.models.contains(&s.model)
            && self.loads.iter().any(|l| numbers::same_load(*l, s.load_n))
    }

    /// The x and y ranges shared by every panel, and the length of the P3 segment (N).
    fn ranges(&self, (pw, ph): (u32, u32)) -> ((f64, f64), (f64, f64), f64) {
        let pts: Vec<[f64; 2]> = self
            .fig
            .sets
            .iter()
            .filter(|s| self.shown(s))
            .flat_map(|s| {
                s.points
                    .iter()
                    .chain(&s.hull)
                    .chain(std::iter::once(&s.full_loading))
                    .copied()
            })
            .filter(finite)
            .chain(std::iter::once([0.0, 0.0]))
            .collect();
        let pad = |(lo, hi): (f64, f64)| panels::padded(Some((lo, hi)), (0.0, 1.0), 0.08, 1.0);
        let mut xr = pad(panels::finite_extent(pts.iter().map(|p| p[0])).unwrap_or((0.0, 1.0)));
        let mut yr = pad(panels::finite_extent(pts.iter().map(|p| p[1])).unwrap_or((0.0, 1.0)));
        let len = (xr.1 - xr.0).min(yr.1 - yr.0) / 3.0;
        if self.fig.orientation.is_empty() {
            return (xr, yr, len);
        }
        // Make room for the P3 segments and their labels.
        for (posture, u) in &self.fig.orientation {
            if !self.postures.contains(posture) || !finite(u) {
                continue;
            }
            let n = u[0].hypot(u[1]);
            if n == 0.0 {
                continue;
            }
            let tip = [u[0] / n * len * 1.25, u[1] / n * len * 1.25];
            xr = (xr.0.min(tip[0]), xr.1.max(tip[0]));
            yr = (yr.0.min(tip[1]), yr.1.max(tip[1]));
        }
        // The same scale on both axes, so that angles are true.
        let s = ((xr.1 - xr.0) / pw as f64).max((yr.1 - yr.0) / ph as f64);
        let grow = |(lo, hi): (f64, f64), px: u32| {
            let extra = 0.5 * (s * px as f64 - (hi - lo));
            (lo - extra, hi + extra)
        };
        (grow(xr, pw), grow(yr, ph), len)
    }

    /// The sets of a panel, each with the index of its load.
    fn sets_of(&self, posture: &str, model: &str) -> Vec<(usize, &FeasibleSet)> {
        self.fig
            .sets
            .iter()
            .filter(|s| s.posture == posture && s.model == model)
            .filter_map(|s| {
                self.loads
                    .iter()
                    .position(|l| numbers::same_load(*l, s.load_n))
                    .map(|i| (i, s))
            })
            .collect()
    }

    /// One posture and model: its caption, axes, the zero lines, P3, the sets and the origin.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        posture: &str,
        model: &str,
        (xlo, xhi): (f64, f64),
        (ylo, yhi): (f64, f64),
        p3_len: f64,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let area = panels::draw_caption(
            area,
            &format!("{posture}: {model} model"),
            panels::Scale::ONE,
        )?;
        let mut chart = panels::chart_builder(&area, panels::Scale::ONE)
            .build_cartesian_2d(xlo..xhi, ylo..yhi)?;
        panels::axes(&mut chart.configure_mesh(), panels::Scale::ONE)
            .x_desc(self.fig.x_label.as_str())
            .y_desc(self.fig.y_label.as_str())
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| numbers::tick_label(*v, xhi - xlo))
            .y_label_formatter(&|v| numbers::tick_label(*v, yhi - ylo))
            .draw()?;
        draw_zero_axes(&mut chart, (xlo, xhi), (ylo, yhi))?;
        if let Some((_, u)) = self.fig.orientation.iter().find(|(p, _)| p == posture) {
            draw_p3(&mut chart, *u, p3_len)?;
        }
        let mut sets = self.sets_of(posture, model);
        if sets.is_empty() {
            panels::draw_chart_note(chart.plotting_area(), "no data")?;
        }
        // Largest load first, so that its fill lies underneath.
        sets.sort_by_key(|(i, _)| std::cmp::Reverse(*i));
        draw_sets(
            &mut chart,
            &sets,
            palette::model_color(model),
            self.loads.len(),
        )?;
        chart.draw_series(std::iter::once(Cross::new(
            (0.0, 0.0),
            7,
            BLACK.stroke_width(2),
        )))?;
        if let Some((_, u)) = self.fig.orientation.iter().find(|(p, _)| p == posture) {
            draw_p3_label(&mut chart, *u, p3_len)?;
        }
        Ok(())
    }
}

/// Thin grey lines along x = 0 and y = 0 where they are in range.
fn draw_zero_axes<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    (xlo, xhi): (f64, f64),
    (ylo, yhi): (f64, f64),
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let zero = palette::REFERENCE_GREY.mix(0.7).stroke_width(1);
    if xlo < 0.0 && xhi > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, ylo), (0.0, yhi)],
            zero,
        )))?;
    }
    if ylo < 0.0 && yhi > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xlo, 0.0), (xhi, 0.0)],
            zero,
        )))?;
    }
    Ok(())
}

/// The finite vertices of a set's hull.
fn hull_points(s: &FeasibleSet) -> Vec<(f64, f64)> {
    s.hull
        .iter()
        .filter(|p| finite(p))
        .map(|p| (p[0], p[1]))
        .collect()
}

/// The sets (with their load indices, of `nl` loads) in shades of `base`: the fills first,
/// then the outlines, then the patterns' points and the full-loading rings on top.
fn draw_sets<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    sets: &[(usize, &FeasibleSet)],
    base: RGBColor,
    nl: usize,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    for (i, s) in sets {
        let hull = hull_points(s);
        if hull.len() >= 3 {
            let c = palette::load_shade(base, *i, nl);
            chart.draw_series(std::iter::once(Polygon::new(hull, c.mix(0.22).filled())))?;
        }
    }
    for (i, s) in sets {
        let mut hull = hull_points(s);
        if hull.len() >= 2 {
            let c = palette::load_shade(base, *i, nl);
            hull.push(hull[0]);
            chart.draw_series(std::iter::once(PathElement::new(hull, c.stroke_width(2))))?;
        }
    }
    for (i, s) in sets {
        let c = palette::load_shade(base, *i, nl);
        chart.draw_series(
            s.points
                .iter()
                .filter(|p| finite(p))
                .map(|p| Circle::new((p[0], p[1]), 4, c.filled())),
        )?;
        if finite(&s.full_loading) {
            let p = (s.full_loading[0], s.full_loading[1]);
            chart.draw_series(std::iter::once(
                EmptyElement::at(p)
                    + Circle::new((0, 0), 9, WHITE.stroke_width(4))
                    + Circle::new((0, 0), 9, palette::darken(c, 0.2).stroke_width(2)),
            ))?;
        }
    }
    Ok(())
}

fn draw_p3_label<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    u: [f64; 2],
    len: f64,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let n = u[0].hypot(u[1]);
    if !(n > 0.0 && n.is_finite() && len.is_finite()) {
        return Ok(());
    }
    let at = (u[0] / n * len * 1.16, u[1] / n * len * 1.16);
    let ink = palette::darken(palette::BONE_LINE, 0.4);
    let style = text::bold(text::LEGEND_SIZE)
        .color(&ink)
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart.draw_series(std::iter::once(
        EmptyElement::at(at)
            + Rectangle::new([(-14, -11), (14, 11)], WHITE.mix(0.85).filled())
            + Text::new("P3", (0, 0), style),
    ))?;
    Ok(())
}

fn draw_p3<DB: DrawingBackend>(
    chart: &mut panels::Chart<'_, DB>,
    u: [f64; 2],
    len: f64,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let n = u[0].hypot(u[1]);
    if !(n > 0.0 && n.is_finite() && len.is_finite()) {
        return Ok(());
    }
    let (ux, uy) = (u[0] / n, u[1] / n);
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (ux * len, uy * len)],
        palette::BONE_LINE.mix(0.8).stroke_width(8),
    )))?;
    Ok(())
}
