//! Drawing a [`Picture`] with plotters, on any backend (SVG and PNG share this code), in the
//! drawing layer's palette, fonts and panel layout at a [`Scale`] that follows the width.

use std::error::Error;
use std::iter::once;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::geometry::{Bounds, P2, Placer, View, clip_segment};
use super::tension::{SLACK_N, is_slack, tension_width};
use super::{Item, MuscleMark, Panel, Picture};
use crate::plot::numbers::format_force;
use crate::plot::output::Figure;
use crate::plot::palette::{
    BONE_FILL, BONE_LABEL, BONE_LINE, MUSCLE, PULLEY_FILL, PULLEY_LINE, structure_color,
};
use crate::plot::panels::{self, CAPTION_HEIGHT, Chart, MARGIN, Scale, X_LABEL_AREA, Y_LABEL_AREA};
use crate::plot::text::{self, LABEL_SIZE, LEGEND_SIZE, TICK_SIZE};

/// The width (px) at which the picture is at [`Scale::ONE`].
const BASE_WIDTH: f64 = 1800.0;
/// Width of the legend column (px at natural size).
const LEGEND_W: f64 = 500.0;
/// Height of one legend row (px at natural size).
const ROW: f64 = 25.0;
/// Smallest height of a panel's plotting area (px at natural size).
const MIN_PLOT_H: f64 = 120.0;

/// Where everything goes, in pixels.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Picture size (px).
    pub size: (u32, u32),
    /// Scale of every length and font relative to a 1800 px wide picture.
    pub(crate) scale: Scale,
    /// Height of the heading (title and its lines) (px).
    pub(crate) title_h: u32,
    /// Width of the panels (px); the legend is to their right.
    pub(crate) panel_w: u32,
    /// Height of each panel, top to bottom (px).
    pub(crate) panels: Vec<u32>,
    /// Shared horizontal range of the panels (mm).
    pub(crate) x_range: (f64, f64),
}

impl Layout {
    /// Sizes the picture: the panels share one mm-to-pixel scale, set by the width, and each
    /// panel is as tall as its content at that scale.
    pub fn new(pic: &Picture, width: u32) -> Layout {
        let s = Scale(width as f64 / BASE_WIDTH);
        let panel_w = width - s.px(LEGEND_W) as u32;
        let x_range = pic
            .panels
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, p| {
                (r.0.min(p.bounds.x0), r.1.max(p.bounds.x1))
            });
        let plot_w = panel_w as f64 - s.size(2 * MARGIN + Y_LABEL_AREA) as f64;
        let px_per_mm = plot_w / (x_range.1 - x_range.0);
        let title_h = panels::heading_height(pic.title.len().saturating_sub(1), s);
        let frame_h = s.size(CAPTION_HEIGHT + 2 * MARGIN + X_LABEL_AREA) as f64;
        let heights: Vec<u32> = pic
            .panels
            .iter()
            .map(|p| {
                let plot_h = (p.bounds.height() * px_per_mm).max(MIN_PLOT_H * s.0);
                (frame_h + plot_h).ceil() as u32
            })
            .collect();
        let bottom = title_h + heights.iter().sum::<u32>() + s.size(10);
        let legend_rows = pic.structures.len() + 5 + 5 + pic.loads.len() + 4 * 2;
        let legend_h = title_h + ((legend_rows as f64 + 2.0) * ROW * s.0) as u32;
        Layout {
            size: (width, bottom.max(legend_h)),
            scale: s,
            title_h,
            panel_w,
            panels: heights,
            x_range,
        }
    }
}

/// A picture with its layout, ready to be drawn.
pub struct Drawing<'a> {
    /// What to draw.
    pub pic: &'a Picture,
    /// Where.
    pub lay: &'a Layout,
}

impl Figure for Drawing<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let (pic, lay) = (self.pic, self.lay);
        let (heading, lines) = pic
            .title
            .split_first()
            .map_or(("", &[][..]), |(h, l)| (h, l));
        let body = panels::draw_heading(root, heading, lines, lay.scale)?;
        let (left, _) = body.split_horizontally(lay.panel_w);
        for (panel, area) in pic
            .panels
            .iter()
            .zip(panels::column(&left, lay.panels.iter().copied()))
        {
            draw_panel(&area, panel, pic, lay)?;
        }
        draw_legend(root, pic, lay)
    }
}

/// A caption with the number of far anchors left out, if any.
fn caption(panel: &Panel) -> String {
    let mut caption = panel.view.caption().to_string();
    if panel.off_view > 0 {
        caption.push_str(&format!(
            "  ({} far fixed anchors not shown; strings to them are cut at the frame)",
            panel.off_view
        ));
    }
    caption
}

/// One view: its caption, axes at equal mm per pixel, then bones and strings far to near,
/// fixed nodes, muscles, bone labels and the names of the panel's sides.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    pic: &Picture,
    lay: &Layout,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let rest = panels::draw_caption(area, &caption(panel), lay.scale)?;
    let (mut chart, frame, mm_per_px) = panel_chart(&rest, panel, lay)?;
    let s = lay.scale;
    for item in &panel.items {
        match item {
            Item::Bone { outline, pulley } => draw_bone(&mut chart, outline, *pulley, s)?,
            Item::Segment {
                a,
                b,
                structure,
                tension,
            } => {
                // Strings to far anchors are cut at the frame.
                if let Some(ends) = clip_segment(*a, *b, &frame) {
                    let c = structure_color(&pic.structures[*structure].name);
                    draw_segment(&mut chart, ends, c, *tension, pic.max_tension, s)?;
                }
            }
        }
    }
    draw_fixed(&mut chart, &panel.fixed, &frame, s)?;
    // Labels are placed so that none covers another: muscles first, then bones.
    let mut labels = Labels {
        placer: Placer::default(),
        mm_per_px,
    };
    for m in &panel.muscles {
        draw_muscle(&mut chart, m, &frame, &mut labels, s)?;
    }
    draw_bone_labels(&mut chart, &panel.labels, &frame, &mut labels, s)?;
    draw_side_names(&mut chart, panel.view, &frame, mm_per_px, s)
}

/// The chart of a panel: the shared x range, the panel's y range, grown so that a mm is as
/// many pixels across as up; with its frame (mm) and mm per pixel.
fn panel_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &Panel,
    lay: &Layout,
) -> Result<(Chart<'a, DB>, Bounds, f64), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let s = lay.scale;
    let build =
        |b: &Bounds| panels::chart_builder(area, s).build_cartesian_2d(b.x0..b.x1, b.y0..b.y1);
    let content = Bounds {
        x0: lay.x_range.0,
        x1: lay.x_range.1,
        ..panel.bounds
    };
    // The plotting area's size in pixels, to give both axes the same mm per pixel.
    let (w_px, h_px) = build(&content)?.plotting_area().dim_in_pixel();
    let frame = content.fit_aspect(w_px as f64, h_px as f64);
    let mm_per_px = frame.width() / w_px as f64;
    let mut chart = build(&frame)?;
    let view = panel.view;
    // Rounded, and without a "-0".
    let y_fmt = move |v: &f64| format!("{:.0}", view.vertical_tick(*v).round() + 0.0);
    let x_fmt = |v: &f64| format!("{:.0}", v.round() + 0.0);
    panels::axes(&mut chart.configure_mesh(), s)
        .x_desc("x (mm, + distal; origin at the MCP centre)")
        .y_desc(view.vertical_axis())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels((w_px as f64 / (70.0 * s.0)) as usize)
        .y_labels(((h_px as f64 / (55.0 * s.0)) as usize).max(3))
        .draw()?;
    Ok((chart, frame, mm_per_px))
}

/// A bone or pulley: its outline filled translucent, then stroked.
fn draw_bone<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    outline: &[P2],
    pulley: bool,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (fill, line) = if pulley {
        (PULLEY_FILL.mix(0.6), PULLEY_LINE)
    } else {
        (BONE_FILL.mix(0.55), BONE_LINE)
    };
    chart.draw_series(once(Polygon::new(outline.to_vec(), fill.filled())))?;
    let mut closed = outline.to_vec();
    closed.extend(outline.first().copied());
    chart.draw_series(once(PathElement::new(
        closed,
        line.stroke_width(s.line(1.5)),
    )))?;
    Ok(())
}

/// One element from `a` to `b` in colour `c`: thin and faint when slack, else as wide as its
/// tension says, with round ends that join it to its neighbours.
fn draw_segment<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (a, b): (P2, P2),
    c: RGBColor,
    tension: f64,
    max_tension: f64,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    if is_slack(tension) {
        chart.draw_series(once(PathElement::new(
            vec![a, b],
            c.mix(0.45).stroke_width(s.line(1.0)),
        )))?;
        return Ok(());
    }
    let w = s.line(tension_width(tension, max_tension) as f64);
    chart.draw_series(once(PathElement::new(vec![a, b], c.stroke_width(w))))?;
    if w >= 3 {
        chart.draw_series(
            [a, b]
                .into_iter()
                .map(|p| Circle::new(p, (w as f64 / 2.0 - 0.5).max(1.0), c.filled())),
        )?;
    }
    Ok(())
}

/// Fixed nodes in the frame, as black squares edged white.
fn draw_fixed<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    fixed: &[P2],
    frame: &Bounds,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let r = s.px(4.0).max(2);
    chart.draw_series(fixed.iter().filter(|p| frame.contains(**p)).map(|p| {
        EmptyElement::at(*p)
            + Rectangle::new([(-r, -r), (r, r)], BLACK.filled())
            + Rectangle::new([(-r, -r), (r, r)], WHITE.stroke_width(1))
    }))?;
    Ok(())
}

/// The labels placed in a panel so far, and the panel's mm per pixel.
struct Labels {
    placer: Placer,
    mm_per_px: f64,
}

impl Labels {
    /// The size (mm) of `text` in `style`.
    fn size_mm(&self, text: &str, style: &TextStyle) -> P2 {
        let (w, h) = text::text_size(text, style);
        (w as f64 * self.mm_per_px, h as f64 * self.mm_per_px)
    }
}

/// `style` anchored at the fraction `hx` of its width left of the anchor and `vy` of its
/// height below it (rounded to left, centre or right; bottom, centre or top).
fn anchored<'s>(style: &TextStyle<'s>, hx: f64, vy: f64) -> TextStyle<'s> {
    let h = if hx < 0.25 {
        HPos::Left
    } else if hx > 0.75 {
        HPos::Right
    } else {
        HPos::Center
    };
    let v = if vy < 0.25 {
        VPos::Bottom
    } else if vy > 0.75 {
        VPos::Top
    } else {
        VPos::Center
    };
    style.clone().pos(Pos::new(h, v))
}

/// A muscle: its dashed line of action toward the origin (× where in the frame), a ring at
/// its loaded node, and, when it pulls, an arrow and a label with its force. A muscle at 0 N
/// gets only a faint ring and line (the legend lists it).
fn draw_muscle<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    m: &MuscleMark,
    frame: &Bounds,
    labels: &mut Labels,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let active = m.force > 0.0;
    let tone = if active {
        MUSCLE.mix(1.0)
    } else {
        MUSCLE.mix(0.35)
    };
    let d = (m.origin.0 - m.node.0, m.origin.1 - m.node.1);
    let len = (d.0 * d.0 + d.1 * d.1).sqrt();
    if len > 1e-6 {
        if let Some((p, q)) = clip_segment(m.node, m.origin, frame) {
            chart.draw_series(once(DashedPathElement::new(
                vec![p, q],
                s.px(9.0),
                s.px(6.0),
                tone.mix(if active { 0.8 } else { 0.35 })
                    .stroke_width(s.line(1.5)),
            )))?;
        }
        if frame.contains(m.origin) {
            let x = s.px(6.0);
            chart.draw_series(once(
                EmptyElement::at(m.origin)
                    + PathElement::new(vec![(-x, -x), (x, x)], tone.stroke_width(2))
                    + PathElement::new(vec![(-x, x), (x, -x)], tone.stroke_width(2)),
            ))?;
        }
    }
    let ring = s.px(5.0).max(3);
    chart.draw_series(once(
        EmptyElement::at(m.node)
            + Circle::new((0, 0), ring, WHITE.filled())
            + Circle::new((0, 0), ring, tone.stroke_width(s.line(2.0))),
    ))?;
    if !active {
        return Ok(());
    }
    let (at, hx, vy) = if len < 1e-6 {
        // The line of action points straight at or away from the observer.
        let gap = 10.0 * s.0 * labels.mm_per_px;
        ((m.node.0 + gap, m.node.1), 0.0, 0.5)
    } else {
        draw_arrow(
            chart,
            m.node,
            (d.0 / len, d.1 / len),
            len,
            labels.mm_per_px,
            s,
        )?
    };
    let label = format!("{} {}", m.name, format_force(m.force));
    let style = text::bold(s.font(LEGEND_SIZE)).color(&MUSCLE);
    let size = labels.size_mm(&label, &style);
    let shifts = [0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0];
    let at = labels.placer.place(at, size, hx, vy, &shifts).unwrap_or(at);
    chart.draw_series(once(Text::new(label, at, anchored(&style, hx, vy))))?;
    Ok(())
}

/// An arrow from `node` along the unit vector `u`, 60 px long or `len` mm if shorter; returns
/// where its label goes and how the label is anchored there (see [`anchored`]): beyond the
/// tip, on the side the arrow points to, or just above a nearly horizontal arrow.
fn draw_arrow<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    node: P2,
    u: P2,
    len: f64,
    mm_per_px: f64,
    s: Scale,
) -> Result<(P2, f64, f64), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let arrow_mm = 60.0 * s.0 * mm_per_px;
    let l = arrow_mm.min(len);
    let tip = (node.0 + l * u.0, node.1 + l * u.1);
    let head = 0.3 * arrow_mm;
    let base = (tip.0 - head * u.0, tip.1 - head * u.1);
    let n = (-u.1 * head * 0.45, u.0 * head * 0.45);
    chart.draw_series(once(PathElement::new(
        vec![node, base],
        MUSCLE.stroke_width(s.line(3.0)),
    )))?;
    chart.draw_series(once(Polygon::new(
        vec![
            tip,
            (base.0 + n.0, base.1 + n.1),
            (base.0 - n.0, base.1 - n.1),
        ],
        MUSCLE.filled(),
    )))?;
    let gap = 6.0 * s.0 * mm_per_px;
    let hx = if u.0 < -0.3 {
        1.0
    } else if u.0 > 0.3 {
        0.0
    } else {
        0.5
    };
    let (lift, vy) = if u.1 > 0.3 {
        (0.0, 0.0)
    } else if u.1 < -0.3 {
        (0.0, 1.0)
    } else {
        (3.0 * s.0 * mm_per_px, 0.0)
    };
    Ok(((tip.0 + gap * u.0, tip.1 + gap * u.1 + lift), hx, vy))
}

/// Bone labels, faint, joints first; one that would cover another label is left out.
fn draw_bone_labels<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    bone_labels: &[(String, P2)],
    frame: &Bounds,
    labels: &mut Labels,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let ink = BONE_LABEL.mix(0.75);
    let style = text::text(s.font(TICK_SIZE)).color(&ink);
    let mut sorted: Vec<&(String, P2)> = bone_labels.iter().collect();
    sorted.sort_by_key(|(t, _)| match t.len() {
        3 => 0,
        2 => 1,
        _ => 2,
    });
    for (text, p) in sorted {
        if !frame.contains(*p) {
            continue;
        }
        let size = labels.size_mm(text, &style);
        if let Some(at) = labels.placer.place(*p, size, 0.5, 0.5, &[0.0]) {
            chart.draw_series(once(Text::new(
                text.clone(),
                at,
                anchored(&style, 0.5, 0.5),
            )))?;
        }
    }
    Ok(())
}

/// Which side of the panel is which: its top and bottom named at the left, "distal" at the
/// bottom right.
fn draw_side_names<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    view: View,
    frame: &Bounds,
    mm_per_px: f64,
    s: Scale,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (up, down) = view.up_down();
    let ink = BLACK.mix(0.6);
    let side = text::italic(s.font(LABEL_SIZE - 1)).color(&ink);
    let inset = 8.0 * s.0 * mm_per_px;
    chart.draw_series([
        Text::new(
            up.to_string(),
            (frame.x0 + inset, frame.y1 - inset),
            side.clone().pos(Pos::new(HPos::Left, VPos::Top)),
        ),
        Text::new(
            down.to_string(),
            (frame.x0 + inset, frame.y0 + inset),
            side.clone().pos(Pos::new(HPos::Left, VPos::Bottom)),
        ),
        Text::new(
            "distal →".to_string(),
            (frame.x1 - inset, frame.y0 + inset),
            side.pos(Pos::new(HPos::Right, VPos::Bottom)),
        ),
    ])?;
    Ok(())
}

/// The legend column right of the panels, filled from the top: headers, and rows of a
/// sample (mark or line) with its label.
struct LegendColumn<'r, DB: DrawingBackend> {
    root: &'r DrawingArea<DB, Shift>,
    s: Scale,
    /// Left edge of the samples (px).
    x0: i32,
    /// Width of a sample (px).
    sample: i32,
    /// Height of a row (px).
    row: i32,
    /// Top of the next row (px).
    y: i32,
}

impl<DB: DrawingBackend> LegendColumn<'_, DB>
where
    DB::ErrorType: 'static,
{
    /// The vertical centre of the next row (px).
    fn mid(&self) -> i32 {
        self.y + self.row / 2
    }

    fn header(&mut self, s: &str) -> Result<(), Box<dyn Error>> {
        self.y += self.s.px(8.0);
        let style = text::bold(self.s.font(LABEL_SIZE));
        self.root
            .draw(&Text::new(s.to_string(), (self.x0, self.y), style))?;
        self.y += self.row;
        Ok(())
    }

    /// Writes `s` beside the sample of the current row and moves to the next row.
    fn label(&mut self, s: impl Into<String>) -> Result<(), Box<dyn Error>> {
        let style = text::text(self.s.font(LEGEND_SIZE)).pos(Pos::new(HPos::Left, VPos::Center));
        let tx = self.x0 + self.sample + self.s.px(12.0);
        self.root
            .draw(&Text::new(s.into(), (tx, self.mid()), style))?;
        self.y += self.row;
        Ok(())
    }

    /// A line sample across the current row.
    fn line(&self, style: ShapeStyle) -> Result<(), Box<dyn Error>> {
        let y = self.mid();
        self.root.draw(&PathElement::new(
            vec![(self.x0, y), (self.x0 + self.sample, y)],
            style,
        ))?;
        Ok(())
    }
}

/// The legend: structure colours with their largest tensions, the tension scale, the marks
/// and the muscles' loads.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pic: &Picture,
    lay: &Layout,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let s = lay.scale;
    let mut col = LegendColumn {
        root,
        s,
        x0: lay.panel_w as i32 + s.px(10.0),
        sample: s.px(44.0),
        row: s.px(ROW),
        y: lay.title_h as i32 + s.px(10.0),
    };
    col.header("Structures (colour; largest tension)")?;
    for st in &pic.structures {
        col.line(structure_color(&st.name).stroke_width(s.line(5.0)))?;
        let max = if is_slack(st.max_tension) {
            "slack".to_string()
        } else {
            format_force(st.max_tension)
        };
        col.label(format!("{}  {max}", st.name.replace('_', " ")))?;
    }
    col.header("Tension (line width)")?;
    if pic.max_tension > 0.0 {
        for frac in [1.0, 0.5, 0.2, 0.05] {
            let t = frac * pic.max_tension;
            let w = s.line(tension_width(t, pic.max_tension) as f64);
            col.line(MUSCLE.stroke_width(w))?;
            col.label(format_force(t))?;
        }
    }
    col.line(MUSCLE.mix(0.45).stroke_width(s.line(1.0)))?;
    col.label(format!("slack (< {SLACK_N:.0e} N): thin, faint"))?;
    legend_marks(&mut col)?;
    col.header("Muscles (force, origin in mm)")?;
    for (name, force, o) in &pic.loads {
        let style = text::text(s.font(LEGEND_SIZE)).pos(Pos::new(HPos::Left, VPos::Center));
        let line = format!(
            "{name} {}  ({:.0}, {:.0}, {:.0})",
            format_force(*force),
            o[0],
            o[1],
            o[2]
        );
        root.draw(&Text::new(line, (col.x0, col.mid()), style))?;
        col.y += col.row;
    }
    Ok(())
}

/// The legend's marks: fixed node, muscle end, line of action, bone and pulley.
fn legend_marks<DB: DrawingBackend>(col: &mut LegendColumn<'_, DB>) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (root, s, x0, sample) = (col.root, col.s, col.x0, col.sample);
    col.header("Marks")?;
    let (cx, cy, r) = (x0 + sample / 2, col.mid(), s.px(4.0).max(2));
    root.draw(&Rectangle::new(
        [(cx - r, cy - r), (cx + r, cy + r)],
        BLACK.filled(),
    ))?;
    col.label("fixed node (attachment, insertion)")?;

    let (cy, ring) = (col.mid(), s.px(5.0).max(3));
    root.draw(&PathElement::new(
        vec![(x0 + ring, cy), (x0 + sample - s.px(8.0), cy)],
        MUSCLE.stroke_width(s.line(3.0)),
    ))?;
    root.draw(&Polygon::new(
        vec![
            (x0 + sample, cy),
            (x0 + sample - s.px(10.0), cy - s.px(5.0)),
            (x0 + sample - s.px(10.0), cy + s.px(5.0)),
        ],
        MUSCLE.filled(),
    ))?;
    root.draw(&Circle::new((x0 + ring, cy), ring, WHITE.filled()))?;
    root.draw(&Circle::new(
        (x0 + ring, cy),
        ring,
        MUSCLE.stroke_width(s.line(2.0)),
    ))?;
    col.label("muscle end, pulled toward its origin")?;

    let cy = col.mid();
    root.draw(&DashedPathElement::new(
        vec![(x0, cy), (x0 + sample, cy)],
        s.px(9.0),
        s.px(6.0),
        MUSCLE.mix(0.8).stroke_width(s.line(1.5)),
    ))?;
    col.label("line of action (× origin, where in view)")?;

    for (fill, edge, what) in [
        (BONE_FILL.mix(0.55), BONE_LINE, "bone: shaft, joint head"),
        (PULLEY_FILL.mix(0.6), PULLEY_LINE, "pulley (a-e)"),
    ] {
        let (a, c) = (
            (x0 + s.px(4.0), col.y + s.px(5.0)),
            (x0 + sample - s.px(4.0), col.y + col.row - s.px(5.0)),
        );
        root.draw(&Rectangle::new([a, c], fill.filled()))?;
        root.draw(&Rectangle::new([a, c], edge.stroke_width(s.line(1.5))))?;
        col.label(what)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A picture of one 100 mm x 20 mm panel, with a heading of two lines.
    fn one_panel() -> Picture {
        Picture {
            title: vec!["t".into(), "loads".into()],
            panels: vec![Panel {
                view: View::Dorsal,
                items: vec![],
                fixed: vec![],
                muscles: vec![],
                labels: vec![],
                bounds: Bounds {
                    x0: 0.0,
                    x1: 100.0,
                    y0: 0.0,
                    y1: 20.0,
                },
                off_view: 0,
            }],
            structures: vec![],
            max_tension: 0.0,
            loads: vec![],
        }
    }

    #[test]
    fn the_layout_scales_with_the_width() {
        let full = Layout::new(&one_panel(), 1800);
        assert_eq!(full.scale, Scale::ONE);
        // 1800 px less the 500 px legend; the plot is 1300 less 2 x 14 margin and 72 labels
        // = 1200 px for 100 mm, so 20 mm are 240 px, under a 32 px caption and above 14 + 14
        // margin and 52 px of labels.
        assert_eq!(full.panel_w, 1300);
        assert_eq!(full.panels, [32 + 14 + 14 + 52 + 240]);
        // The heading: 56 px of title, one 24 px line and 4 px below it.
        assert_eq!(full.title_h, 56 + 24 + 4);
        let half = Layout::new(&one_panel(), 900);
        assert_eq!(half.scale, Scale(0.5));
        assert_eq!(half.panel_w, 650);
        assert_eq!(half.panels, [full.panels[0] / 2]);
        assert_eq!(half.title_h, full.title_h / 2);
    }
}
