//! Drawing a [`Picture`] with plotters, on any backend (SVG and PNG share this code).

use std::iter::once;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::geometry::{Bounds, P2, Placer, clip_segment};
use super::style::{SLACK_N, format_force, is_slack, structure_color, tension_width};
use super::{Item, Panel, Picture};

// Sizes at a width of 1800 px; everything scales with the width.
const BASE_WIDTH: f64 = 1800.0;
const LEGEND_W: f64 = 500.0;
const CAPTION_H: f64 = 34.0;
const MARGIN: f64 = 14.0;
const X_LABELS: f64 = 52.0;
const Y_LABELS: f64 = 80.0;
const ROW: f64 = 25.0;
const MIN_PLOT_H: f64 = 120.0;

const BONE_FILL: RGBColor = RGBColor(225, 208, 170);
const BONE_LINE: RGBColor = RGBColor(125, 108, 78);
const PULLEY_FILL: RGBColor = RGBColor(115, 120, 150);
const PULLEY_LINE: RGBColor = RGBColor(55, 60, 90);
const MUSCLE: RGBColor = RGBColor(60, 60, 60);

/// Where everything goes, in pixels.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Picture size (px).
    pub size: (u32, u32),
    /// Scale of every length and font relative to a 1800 px wide picture.
    pub f: f64,
    /// Height of the title band (px).
    pub title_h: u32,
    /// Width of the panels (px); the legend is to their right.
    pub panel_w: u32,
    /// Top and height of each panel (px).
    pub panels: Vec<(u32, u32)>,
    /// Shared horizontal range of the panels (mm).
    pub x_range: (f64, f64),
}

impl Layout {
    /// Sizes the picture: the panels share one mm-to-pixel scale, set by the width, and each
    /// panel is as tall as its content at that scale.
    pub fn new(pic: &Picture, width: u32) -> Layout {
        let f = width as f64 / BASE_WIDTH;
        let panel_w = width - (LEGEND_W * f).round() as u32;
        let x_range = pic
            .panels
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, p| {
                (r.0.min(p.bounds.x0), r.1.max(p.bounds.x1))
            });
        let plot_w = panel_w as f64 - (2.0 * MARGIN + Y_LABELS) * f;
        let px_per_mm = plot_w / (x_range.1 - x_range.0);
        let title_h = ((20.0 + 36.0 + 26.0 * (pic.title.len() as f64 - 1.0) + 10.0) * f) as u32;
        let mut top = title_h;
        let mut panels = Vec::new();
        for p in &pic.panels {
            let plot_h = (p.bounds.height() * px_per_mm).max(MIN_PLOT_H * f);
            let h = ((CAPTION_H + 2.0 * MARGIN + X_LABELS) * f + plot_h).ceil() as u32;
            panels.push((top, h));
            top += h;
        }
        let legend_rows = pic.structures.len() + 5 + 5 + pic.loads.len() + 4 * 2;
        let legend_h = title_h + ((legend_rows as f64 + 2.0) * ROW * f) as u32;
        Layout {
            size: (width, (top + (10.0 * f) as u32).max(legend_h)),
            f,
            title_h,
            panel_w,
            panels,
            x_range,
        }
    }

    fn px(&self, v: f64) -> i32 {
        (v * self.f).round() as i32
    }

    fn font(&self, size: f64) -> FontDesc<'static> {
        ("sans-serif", size * self.f).into_font()
    }
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Draws the whole picture on `root` (sized as `lay.size`).
pub fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pic: &Picture,
    lay: &Layout,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let mut y = lay.px(20.0);
    for (i, line) in pic.title.iter().enumerate() {
        let style = if i == 0 {
            lay.font(30.0).style(FontStyle::Bold).color(&BLACK)
        } else {
            lay.font(19.0).color(&BLACK)
        };
        root.draw(&Text::new(line.clone(), (lay.px(20.0), y), style))
            .map_err(err)?;
        y += lay.px(if i == 0 { 36.0 } else { 26.0 });
    }
    for (panel, &(top, h)) in pic.panels.iter().zip(&lay.panels) {
        let area = root.clone().shrink((0, top), (lay.panel_w, h));
        draw_panel(&area, panel, pic, lay)?;
    }
    draw_legend(root, pic, lay)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    pic: &Picture,
    lay: &Layout,
) -> Result<(), String> {
    let f = lay.f;
    let (cap, rest) = area.split_vertically(lay.px(CAPTION_H));
    let mut caption = panel.view.caption().to_string();
    if panel.off_view > 0 {
        caption.push_str(&format!(
            "  ({} far fixed anchors not shown; strings to them are cut at the frame)",
            panel.off_view
        ));
    }
    cap.draw(&Text::new(
        caption,
        (lay.px(MARGIN + Y_LABELS), lay.px(8.0)),
        lay.font(21.0).style(FontStyle::Bold).color(&BLACK),
    ))
    .map_err(err)?;

    let builder = |b: &Bounds| {
        ChartBuilder::on(&rest)
            .margin(lay.px(MARGIN))
            .x_label_area_size(lay.px(X_LABELS))
            .y_label_area_size(lay.px(Y_LABELS))
            .build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)
    };
    let content = Bounds {
        x0: lay.x_range.0,
        x1: lay.x_range.1,
        ..panel.bounds
    };
    // The plotting area's size in pixels, to give both axes the same mm per pixel.
    let (w_px, h_px) = builder(&content)
        .map_err(err)?
        .plotting_area()
        .dim_in_pixel();
    let frame = content.fit_aspect(w_px as f64, h_px as f64);
    let mm_per_px = frame.width() / w_px as f64;
    let mut chart = builder(&frame).map_err(err)?;

    let view = panel.view;
    // Rounded, and without a "-0".
    let y_fmt = move |v: &f64| format!("{:.0}", view.vertical_tick(*v).round() + 0.0);
    let x_fmt = |v: &f64| format!("{:.0}", v.round() + 0.0);
    chart
        .configure_mesh()
        .x_desc("x (mm, + distal; origin at the MCP centre)")
        .y_desc(view.vertical_axis())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels((w_px as f64 / (70.0 * f)) as usize)
        .y_labels(((h_px as f64 / (55.0 * f)) as usize).max(3))
        .label_style(lay.font(16.0))
        .axis_desc_style(lay.font(17.0))
        .bold_line_style(BLACK.mix(0.10))
        .light_line_style(BLACK.mix(0.035))
        .draw()
        .map_err(err)?;

    for item in &panel.items {
        match item {
            Item::Bone { outline, pulley } => {
                let (fill, line) = if *pulley {
                    (PULLEY_FILL.mix(0.6), PULLEY_LINE)
                } else {
                    (BONE_FILL.mix(0.55), BONE_LINE)
                };
                chart
                    .draw_series(once(Polygon::new(outline.clone(), fill.filled())))
                    .map_err(err)?;
                let mut closed = outline.clone();
                closed.extend(outline.first().copied());
                chart
                    .draw_series(once(PathElement::new(
                        closed,
                        line.stroke_width(lay.px(1.5).max(1) as u32),
                    )))
                    .map_err(err)?;
            }
            Item::Segment {
                a: from,
                b: to,
                structure,
                tension,
            } => {
                let c = structure_color(&pic.structures[*structure].name);
                // Strings to far anchors are cut at the frame.
                let Some((a, b)) = clip_segment(*from, *to, &frame) else {
                    continue;
                };
                let (a, b) = (&a, &b);
                if is_slack(*tension) {
                    chart
                        .draw_series(once(PathElement::new(
                            vec![*a, *b],
                            c.mix(0.45).stroke_width(lay.px(1.0).max(1) as u32),
                        )))
                        .map_err(err)?;
                } else {
                    let w = line_px(tension_width(*tension, pic.max_tension), f);
                    chart
                        .draw_series(once(PathElement::new(vec![*a, *b], c.stroke_width(w))))
                        .map_err(err)?;
                    if w >= 3 {
                        // Round joints between consecutive elements.
                        chart
                            .draw_series([*a, *b].into_iter().map(|p| {
                                Circle::new(p, (w as f64 / 2.0 - 0.5).max(1.0), c.filled())
                            }))
                            .map_err(err)?;
                    }
                }
            }
        }
    }

    // Labels are placed so that none covers another: muscles first, then bones.
    let mut placer = Placer::default();
    let text_mm = |text: &str, style: &TextStyle| -> Result<P2, String> {
        let (w, h) = rest.estimate_text_size(text, style).map_err(err)?;
        Ok((w as f64 * mm_per_px, h as f64 * mm_per_px))
    };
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
    let shifts = [0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0];

    // Fixed nodes.
    let r = lay.px(4.0).max(2);
    chart
        .draw_series(panel.fixed.iter().filter(|p| frame.contains(**p)).map(|p| {
            EmptyElement::at(*p)
                + Rectangle::new([(-r, -r), (r, r)], BLACK.filled())
                + Rectangle::new([(-r, -r), (r, r)], WHITE.stroke_width(1))
        }))
        .map_err(err)?;

    // Muscles: arrow from the loaded node toward the origin, dashed line of action. A muscle
    // at 0 N gets only a faint ring and line (the legend lists it).
    let arrow_mm = 60.0 * f * mm_per_px;
    let text_style = lay.font(16.0).style(FontStyle::Bold).color(&MUSCLE);
    for m in &panel.muscles {
        let active = m.force > 0.0;
        let tone = if active {
            MUSCLE.mix(1.0)
        } else {
            MUSCLE.mix(0.35)
        };
        let d = (m.origin.0 - m.node.0, m.origin.1 - m.node.1);
        let len = (d.0 * d.0 + d.1 * d.1).sqrt();
        if len > 1e-6 {
            if let Some((p, q)) = clip_segment(m.node, m.origin, &frame) {
                chart
                    .draw_series(once(DashedPathElement::new(
                        vec![p, q],
                        lay.px(9.0),
                        lay.px(6.0),
                        tone.mix(if active { 0.8 } else { 0.35 })
                            .stroke_width(lay.px(1.5).max(1) as u32),
                    )))
                    .map_err(err)?;
            }
            if frame.contains(m.origin) {
                let s = lay.px(6.0);
                chart
                    .draw_series(once(
                        EmptyElement::at(m.origin)
                            + PathElement::new(vec![(-s, -s), (s, s)], tone.stroke_width(2))
                            + PathElement::new(vec![(-s, s), (s, -s)], tone.stroke_width(2)),
                    ))
                    .map_err(err)?;
            }
        }
        let ring = lay.px(5.0).max(3);
        chart
            .draw_series(once(
                EmptyElement::at(m.node)
                    + Circle::new((0, 0), ring, WHITE.filled())
                    + Circle::new((0, 0), ring, tone.stroke_width(lay.px(2.0).max(1) as u32)),
            ))
            .map_err(err)?;
        if !active {
            continue;
        }
        let label = format!("{} {}", m.name, format_force(m.force));
        let size = text_mm(&label, &text_style)?;
        let (at, hx, vy) = if len < 1e-6 {
            // The line of action points straight at or away from the observer.
            ((m.node.0 + 10.0 * f * mm_per_px, m.node.1), 0.0, 0.5)
        } else {
            let u = (d.0 / len, d.1 / len);
            let l = arrow_mm.min(len);
            let tip = (m.node.0 + l * u.0, m.node.1 + l * u.1);
            let head = 0.3 * arrow_mm;
            let base = (tip.0 - head * u.0, tip.1 - head * u.1);
            let n = (-u.1 * head * 0.45, u.0 * head * 0.45);
            chart
                .draw_series(once(PathElement::new(
                    vec![m.node, base],
                    MUSCLE.stroke_width(lay.px(3.0).max(1) as u32),
                )))
                .map_err(err)?;
            chart
                .draw_series(once(Polygon::new(
                    vec![
                        tip,
                        (base.0 + n.0, base.1 + n.1),
                        (base.0 - n.0, base.1 - n.1),
                    ],
                    MUSCLE.filled(),
                )))
                .map_err(err)?;
            // Beyond the tip, on the side the arrow points to; a nearly horizontal arrow
            // gets its label just above its line of action.
            let gap = 6.0 * f * mm_per_px;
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
                (3.0 * f * mm_per_px, 0.0)
            };
            ((tip.0 + gap * u.0, tip.1 + gap * u.1 + lift), hx, vy)
        };
        let at = placer.place(at, size, hx, vy, &shifts).unwrap_or(at);
        chart
            .draw_series(once(Text::new(label, at, anchored(&text_style, hx, vy))))
            .map_err(err)?;
    }

    // Bone labels, faint; one that would cover another label is left out.
    let label_style = lay.font(15.0).color(&RGBColor(70, 60, 40).mix(0.75));
    let mut labels: Vec<&(String, P2)> = panel.labels.iter().collect();
    labels.sort_by_key(|(t, _)| match t.len() {
        3 => 0,
        2 => 1,
        _ => 2,
    });
    for (text, p) in labels {
        if !frame.contains(*p) {
            continue;
        }
        let size = text_mm(text, &label_style)?;
        if let Some(at) = placer.place(*p, size, 0.5, 0.5, &[0.0]) {
            chart
                .draw_series(once(Text::new(
                    text.clone(),
                    at,
                    anchored(&label_style, 0.5, 0.5),
                )))
                .map_err(err)?;
        }
    }

    // Which side is which.
    let (up, down) = view.up_down();
    let side = lay
        .font(17.0)
        .style(FontStyle::Italic)
        .color(&BLACK.mix(0.6));
    let inset = 8.0 * f * mm_per_px;
    chart
        .draw_series([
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
        ])
        .map_err(err)?;
    Ok(())
}

/// A line width scaled to the picture, at least 1 px.
fn line_px(w: u32, f: f64) -> u32 {
    ((w as f64 * f).round() as u32).max(1)
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pic: &Picture,
    lay: &Layout,
) -> Result<(), String> {
    let f = lay.f;
    let x0 = lay.panel_w as i32 + lay.px(10.0);
    let sample = lay.px(44.0);
    let tx = x0 + sample + lay.px(12.0);
    let row = lay.px(ROW);
    let mut y = lay.title_h as i32 + lay.px(10.0);
    let text = lay
        .font(16.0)
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let header_style = lay.font(18.0).style(FontStyle::Bold).color(&BLACK);

    let header = |y: &mut i32, s: &str| -> Result<(), String> {
        *y += lay.px(8.0);
        root.draw(&Text::new(s.to_string(), (x0, *y), header_style.clone()))
            .map_err(err)?;
        *y += row;
        Ok(())
    };
    let line = |y: i32, style: ShapeStyle| {
        root.draw(&PathElement::new(vec![(x0, y), (x0 + sample, y)], style))
            .map_err(err)
    };
    let label = |y: i32, s: String| root.draw(&Text::new(s, (tx, y), text.clone())).map_err(err);

    header(&mut y, "Structures (colour; largest tension)")?;
    for s in &pic.structures {
        let c = structure_color(&s.name);
        line(y + row / 2, c.stroke_width(lay.px(5.0).max(1) as u32))?;
        label(
            y + row / 2,
            format!(
                "{}  {}",
                s.name.replace('_', " "),
                if is_slack(s.max_tension) {
                    "slack".to_string()
                } else {
                    format_force(s.max_tension)
                }
            ),
        )?;
        y += row;
    }

    header(&mut y, "Tension (line width)")?;
    if pic.max_tension > 0.0 {
        for frac in [1.0, 0.5, 0.2, 0.05] {
            let t = frac * pic.max_tension;
            let w = line_px(tension_width(t, pic.max_tension), f);
            line(y + row / 2, RGBColor(60, 60, 60).stroke_width(w))?;
            label(y + row / 2, format_force(t))?;
            y += row;
        }
    }
    line(
        y + row / 2,
        RGBColor(60, 60, 60)
            .mix(0.45)
            .stroke_width(lay.px(1.0).max(1) as u32),
    )?;
    label(
        y + row / 2,
        format!("slack (< {SLACK_N:.0e} N): thin, faint"),
    )?;
    y += row;

    header(&mut y, "Marks")?;
    let cy = y + row / 2;
    let r = lay.px(4.0).max(2);
    let cx = x0 + sample / 2;
    root.draw(&Rectangle::new(
        [(cx - r, cy - r), (cx + r, cy + r)],
        BLACK.filled(),
    ))
    .map_err(err)?;
    label(cy, "fixed node (attachment, insertion)".into())?;
    y += row;
    let cy = y + row / 2;
    let ring = lay.px(5.0).max(3);
    root.draw(&PathElement::new(
        vec![(x0 + ring, cy), (x0 + sample - lay.px(8.0), cy)],
        MUSCLE.stroke_width(lay.px(3.0).max(1) as u32),
    ))
    .map_err(err)?;
    root.draw(&Polygon::new(
        vec![
            (x0 + sample, cy),
            (x0 + sample - lay.px(10.0), cy - lay.px(5.0)),
            (x0 + sample - lay.px(10.0), cy + lay.px(5.0)),
        ],
        MUSCLE.filled(),
    ))
    .map_err(err)?;
    root.draw(&Circle::new((x0 + ring, cy), ring, WHITE.filled()))
        .map_err(err)?;
    root.draw(&Circle::new(
        (x0 + ring, cy),
        ring,
        MUSCLE.stroke_width(lay.px(2.0).max(1) as u32),
    ))
    .map_err(err)?;
    label(cy, "muscle end, pulled toward its origin".into())?;
    y += row;
    let cy = y + row / 2;
    root.draw(&DashedPathElement::new(
        vec![(x0, cy), (x0 + sample, cy)],
        lay.px(9.0),
        lay.px(6.0),
        MUSCLE.mix(0.8).stroke_width(lay.px(1.5).max(1) as u32),
    ))
    .map_err(err)?;
    label(cy, "line of action (× origin, where in view)".into())?;
    y += row;
    for (fill, edge, what) in [
        (BONE_FILL.mix(0.55), BONE_LINE, "bone: shaft, joint head"),
        (PULLEY_FILL.mix(0.6), PULLEY_LINE, "pulley (a-e)"),
    ] {
        let (a, c) = (
            (x0 + lay.px(4.0), y + lay.px(5.0)),
            (x0 + sample - lay.px(4.0), y + row - lay.px(5.0)),
        );
        root.draw(&Rectangle::new([a, c], fill.filled()))
            .map_err(err)?;
        root.draw(&Rectangle::new(
            [a, c],
            edge.stroke_width(lay.px(1.5).max(1) as u32),
        ))
        .map_err(err)?;
        label(y + row / 2, what.into())?;
        y += row;
    }

    header(&mut y, "Muscles (force, origin in mm)")?;
    for (name, force, o) in &pic.loads {
        root.draw(&Text::new(
            format!(
                "{name} {}  ({:.0}, {:.0}, {:.0})",
                format_force(*force),
                o[0],
                o[1],
                o[2]
            ),
            (x0, y + row / 2),
            text.clone(),
        ))
        .map_err(err)?;
        y += row;
    }
    Ok(())
}
