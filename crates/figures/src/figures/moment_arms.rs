//! The moment-arms command's figure: each muscle's moment arm about each swept joint over
//! its angle, by torque over force (lines) and by tendon excursion (crosses), one panel per
//! joint, written as an SVG only.
//!
//! Unlike the study's figures it is drawn in plotters' own look (its palette, a generic
//! sans-serif font), not the drawing layer's.

use std::error::Error;
use std::path::Path;

use plotters::prelude::*;

/// One moment arm: a muscle about a joint at one angle.
#[derive(Debug, Clone)]
pub struct MomentArmPoint {
    /// Muscle name.
    pub muscle: String,
    /// The joint, as [`MomentArmFigure::joints`] names it.
    pub joint: String,
    /// The joint's angle (deg).
    pub angle_deg: f64,
    /// Joint torque over muscle force at equilibrium (mm).
    pub by_torque_mm: f64,
    /// Minus the derivative of the muscle-tendon path length (mm).
    pub by_excursion_mm: f64,
}

/// Everything the figure shows.
#[derive(Debug, Clone)]
pub struct MomentArmFigure {
    /// The model's name, in each panel's caption.
    pub model: String,
    /// The swept joints, one panel each (left to right), with the largest angle (deg).
    pub joints: Vec<(String, f64)>,
    /// The muscles, one colour each, in legend order.
    pub muscles: Vec<String>,
    /// The moment arms.
    pub points: Vec<MomentArmPoint>,
}

/// Draws `fig` to the SVG file `path` (written to `path` with `.svg.tmp` first, then renamed).
pub fn draw_svg(path: &Path, fig: &MomentArmFigure) -> Result<(), Box<dyn Error>> {
    let rows = &fig.points;
    let model = &fig.model;
    let tmp = path.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, (1500, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = root.split_evenly((1, 3));
        let lo = rows
            .iter()
            .map(|r| r.by_torque_mm.min(r.by_excursion_mm))
            .fold(0.0, f64::min)
            - 1.0;
        let hi = rows
            .iter()
            .map(|r| r.by_torque_mm.max(r.by_excursion_mm))
            .fold(0.0, f64::max)
            + 1.0;
        for ((joint, max), panel) in fig.joints.iter().zip(panels.iter()) {
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("{model}: {joint}"), ("sans-serif", 20))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..*max, lo..hi)?;
            chart
                .configure_mesh()
                .x_desc(format!("{joint} angle (deg)"))
                .y_desc("moment arm (mm, + flexes)")
                .draw()?;
            for (i, m) in fig.muscles.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                let mut pts: Vec<&MomentArmPoint> = rows
                    .iter()
                    .filter(|r| &r.muscle == m && r.joint == *joint)
                    .collect();
                pts.sort_by(|a, b| a.angle_deg.total_cmp(&b.angle_deg));
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|r| (r.angle_deg, r.by_torque_mm)),
                        color.stroke_width(2),
                    ))?
                    .label(format!("{m} (torque/force)"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                chart.draw_series(pts.iter().map(|r| {
                    Cross::new((r.angle_deg, r.by_excursion_mm), 4, color.stroke_width(1))
                }))?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}
