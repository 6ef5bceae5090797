//! The sensitivity heat map: elasticities d ln y / d ln p of outputs (rows) to parameters
//! (columns) on a diverging colour scale.

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{
    numbers,
    output::{self, Figure},
    palette, panels, text,
};

/// What the heat map shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Heatmap {
    /// Title at the top.
    pub title: String,
    /// Output names, one row each (top to bottom).
    pub outputs: Vec<String>,
    /// Parameter names, one column each (left to right), e.g. `E.structure.extensor_medial_band`.
    pub parameters: Vec<String>,
    /// `values[output][parameter]`: the elasticity d ln y / d ln p (dimensionless), NaN where
    /// undefined (a missing entry counts as NaN).
    pub values: Vec<Vec<f64>>,
}

/// The colour scale is clipped at this percentile of the finite |values| (so that one
/// outlier does not wash out the rest); cells beyond it get the end colours.
pub const CAP_PERCENTILE: f64 = 98.0;

const ROW_LABEL_SIZE: u32 = 16;
const COL_LABEL_SIZE: u32 = 15;
const CELL_TEXT_SIZE: u32 = 13;
const BAR_W: i32 = 26;
const BAR_AREA: u32 = 190;
const PAD: u32 = 16;

/// The RdBu diverging scale: dark blue (-1), white (0), dark red (+1).
const STOPS: [(f64, (f64, f64, f64)); 5] = [
    (-1.0, (5.0, 48.0, 97.0)),
    (-0.5, (67.0, 147.0, 195.0)),
    (0.0, (247.0, 247.0, 247.0)),
    (0.5, (214.0, 96.0, 77.0)),
    (1.0, (103.0, 0.0, 31.0)),
];

/// The colour of `t` in [-1, 1] (clamped) on the diverging scale.
pub fn diverging(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(-1.0, 1.0) };
    let k = STOPS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(STOPS.len() - 2);
    let ((t0, a), (t1, b)) = (STOPS[k], STOPS[k + 1]);
    let f = (t - t0) / (t1 - t0);
    let m = |x: f64, y: f64| (x + (y - x) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// The colour scale's cap: the [`CAP_PERCENTILE`]th percentile of the finite |values|
/// (linear interpolation between ranks), and the largest finite |value|; 1 for both when no
/// value is finite and nonzero.
pub fn color_cap(values: &[Vec<f64>]) -> (f64, f64) {
    let mut a: Vec<f64> = values
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .collect();
    a.sort_by(f64::total_cmp);
    let Some(&max) = a.last() else {
        return (1.0, 1.0);
    };
    if max == 0.0 {
        return (1.0, 1.0);
    }
    let r = CAP_PERCENTILE / 100.0 * (a.len() - 1) as f64;
    let (i, f) = (r.floor() as usize, r - r.floor());
    let cap = if i + 1 < a.len() {
        a[i] + f * (a[i + 1] - a[i])
    } else {
        a[i]
    };
    (if cap > 0.0 { cap } else { max }, max)
}

/// The two lines under the title: what the colours mean, and where the scale is clipped.
fn subtitle(l: &Layout) -> [String; 2] {
    let scale = if l.cap < l.max {
        format!(
            "colours clipped at \u{b1}{} ({}th percentile of |value|; largest |value| {}); grey: undefined (NaN)",
            cell_number(l.cap, l.cap),
            numbers::trim_number(CAP_PERCENTILE, 1),
            cell_number(l.max, l.cap),
        )
    } else {
        format!(
            "colour scale \u{b1}{} (the largest |value|); grey: undefined (NaN)",
            cell_number(l.cap, l.cap)
        )
    };
    [
        "elasticity d ln(output) / d ln(parameter): blue negative, white 0, red positive".into(),
        scale,
    ]
}

struct Layout {
    cell: u32,
    left: u32,
    top: u32,
    grid_w: u32,
    grid_h: u32,
    bar_h: u32,
    size: (u32, u32),
    cap: f64,
    max: f64,
}

impl Layout {
    fn of(h: &Heatmap) -> Self {
        let (nr, nc) = (h.outputs.len() as u32, h.parameters.len() as u32);
        let row_w = h
            .outputs
            .iter()
            .map(|s| text::text_size(s, &text::text(ROW_LABEL_SIZE)).0)
            .max()
            .unwrap_or(0);
        let col_h = h
            .parameters
            .iter()
            .map(|s| text::text_size(s, &text::text(COL_LABEL_SIZE)).0)
            .max()
            .unwrap_or(0);
        let cell = if nr == 0 || nc == 0 {
            40
        } else {
            (1300 / nc).min(700 / nr).clamp(24, 64)
        };
        let left = row_w + 2 * PAD;
        let top = panels::heading_height(2, panels::Scale::ONE) + PAD;
        let (grid_w, grid_h) = (nc * cell, nr * cell);
        let bar_h = grid_h.max(280);
        let title_w = text::text_size(&h.title, &text::bold(text::TITLE_SIZE)).0;
        let mut width = (left + grid_w + BAR_AREA + PAD).max(title_w + 60).max(900);
        let (cap, max) = color_cap(&h.values);
        // Below the bar: the undefined swatch (16 + 18 px).
        let height = top + (grid_h + col_h + PAD).max(bar_h + 50) + PAD;
        let mut l = Self {
            cell,
            left,
            top,
            grid_w,
            grid_h,
            bar_h,
            size: (width, height),
            cap,
            max,
        };
        for line in subtitle(&l) {
            width = width.max(text::text_size(&line, &text::text(text::LEGEND_SIZE)).0 + 60);
        }
        l.size.0 = width;
        l
    }
}

struct Plot<'a> {
    h: &'a Heatmap,
    l: Layout,
}

/// Draws the heat map to `STEM.svg` and `STEM.png` (see [`output::render`]); the size follows
/// the number of rows and columns.
///
/// One cell per (output, parameter), coloured on a diverging scale (blue negative, white zero,
/// red positive) symmetric about zero and clipped at the [`CAP_PERCENTILE`]th percentile of
/// |values| (the subtitle gives the cap and the largest |value|); NaN cells grey. Cells large
/// enough carry their value. Column labels are rotated; a colour bar shows the scale.
pub fn draw(stem: &Path, h: &Heatmap) -> Result<(), Box<dyn Error>> {
    let l = Layout::of(h);
    output::render(stem, l.size, &Plot { h, l })
}

/// A cell's value: two decimals (none from 100 on) when the scale reaches 0.2, else three
/// significant digits; `n/a` for NaN.
fn cell_number(v: f64, cap: f64) -> String {
    if cap < 0.2 {
        return numbers::short_number(v);
    }
    if !v.is_finite() {
        return "n/a".into();
    }
    let s = if v.abs() >= 99.5 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

fn rect<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x0, y0): (i32, i32),
    (x1, y1): (i32, i32),
    style: ShapeStyle,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], style))?;
    Ok(())
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let (h, l) = (self.h, &self.l);
        if h.outputs.is_empty() || h.parameters.is_empty() {
            panels::draw_title(root, &h.title)?;
            panels::draw_note(root, "no sensitivities")?;
            return Ok(());
        }
        panels::draw_heading(root, &h.title, &subtitle(l), panels::Scale::ONE)?;
        self.cells(root)?;
        self.labels(root)?;
        let clipped = l.cap < l.max;
        self.color_bar(
            root,
            l.left as i32 + l.grid_w as i32 + 40,
            l.top as i32,
            clipped,
        )
    }
}

impl Plot<'_> {
    /// The coloured cells, with their values where they are large enough, the lines between
    /// them and the frame around them.
    fn cells<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let (h, l) = (self.h, &self.l);
        let c = l.cell as i32;
        let (gx, gy) = (l.left as i32, l.top as i32);
        let annotate = l.cell >= 40;
        let cell_text = text::text(CELL_TEXT_SIZE).pos(Pos::new(HPos::Center, VPos::Center));
        for (r, _) in h.outputs.iter().enumerate() {
            for (k, _) in h.parameters.iter().enumerate() {
                let v = h
                    .values
                    .get(r)
                    .and_then(|row| row.get(k))
                    .copied()
                    .unwrap_or(f64::NAN);
                let (x0, y0) = (gx + k as i32 * c, gy + r as i32 * c);
                let fill = if v.is_finite() {
                    diverging(v / l.cap)
                } else {
                    palette::UNDEFINED_GREY
                };
                rect(root, (x0, y0), (x0 + c, y0 + c), fill.filled())?;
                if annotate {
                    let t = v / l.cap;
                    let ink = if v.is_finite() && t.abs() > 0.55 {
                        WHITE
                    } else {
                        BLACK
                    };
                    root.draw_text(
                        &cell_number(v, l.cap),
                        &cell_text.color(&ink),
                        (x0 + c / 2, y0 + c / 2),
                    )?;
                }
            }
        }
        // Thin white lines between cells, a frame around the grid.
        for k in 1..h.parameters.len() as i32 {
            root.draw(&PathElement::new(
                vec![(gx + k * c, gy), (gx + k * c, gy + l.grid_h as i32)],
                WHITE.stroke_width(1),
            ))?;
        }
        for r in 1..h.outputs.len() as i32 {
            root.draw(&PathElement::new(
                vec![(gx, gy + r * c), (gx + l.grid_w as i32, gy + r * c)],
                WHITE.stroke_width(1),
            ))?;
        }
        rect(
            root,
            (gx, gy),
            (gx + l.grid_w as i32, gy + l.grid_h as i32),
            palette::REFERENCE_GREY.stroke_width(1),
        )?;
        Ok(())
    }

    /// The output names left of the rows and the parameter names under the columns.
    fn labels<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let (h, l) = (self.h, &self.l);
        let c = l.cell as i32;
        let (gx, gy) = (l.left as i32, l.top as i32);
        let row_style = text::text(ROW_LABEL_SIZE).pos(Pos::new(HPos::Right, VPos::Center));
        for (r, name) in h.outputs.iter().enumerate() {
            root.draw_text(name, &row_style, (gx - 8, gy + r as i32 * c + c / 2))?;
        }
        let col_style = text::text(COL_LABEL_SIZE)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Right, VPos::Center));
        for (k, name) in h.parameters.iter().enumerate() {
            root.draw_text(
                name,
                &col_style,
                (gx + k as i32 * c + c / 2, gy + l.grid_h as i32 + 8),
            )?;
        }
        Ok(())
    }

    fn color_bar<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
        clipped: bool,
    ) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let l = &self.l;
        let bh = l.bar_h as i32;
        for py in 0..bh {
            // Top = +cap, bottom = -cap.
            let t = 1.0 - 2.0 * (py as f64 + 0.5) / bh as f64;
            rect(
                root,
                (x, y + py),
                (x + BAR_W, y + py + 1),
                diverging(t).filled(),
            )?;
        }
        rect(
            root,
            (x, y),
            (x + BAR_W, y + bh),
            palette::REFERENCE_GREY.stroke_width(1),
        )?;
        let tick_style = text::text(text::TICK_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
        for (i, t) in [1.0, 0.5, 0.0, -0.5, -1.0].iter().enumerate() {
            let py = y + ((1.0 - t) / 2.0 * bh as f64).round() as i32;
            root.draw(&PathElement::new(
                vec![(x + BAR_W, py), (x + BAR_W + 5, py)],
                BLACK.stroke_width(1),
            ))?;
            let v = t * l.cap;
            let label = match (i, clipped) {
                (0, true) => format!("\u{2265} {}", cell_number(v, l.cap)),
                (4, true) => format!("\u{2264} {}", cell_number(v, l.cap)),
                _ => cell_number(v, l.cap),
            };
            root.draw_text(&label, &tick_style, (x + BAR_W + 9, py))?;
        }
        let desc = text::text(text::LABEL_SIZE)
            .transform(FontTransform::Rotate90)
            .pos(Pos::new(HPos::Center, VPos::Center));
        root.draw_text("elasticity", &desc, (x + BAR_W + 95, y + bh / 2))?;
        // The undefined swatch under the bar.
        let sy = y + bh + 16;
        rect(
            root,
            (x, sy),
            (x + BAR_W, sy + 18),
            palette::UNDEFINED_GREY.filled(),
        )?;
        root.draw_text(
            "undefined",
            &text::text(text::TICK_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
            (x + BAR_W + 9, sy + 9),
        )?;
        Ok(())
    }
}
