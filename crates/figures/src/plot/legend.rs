//! Legend strips: rows of marks with labels, centred, wrapping at the area's width.

use std::error::Error;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::text::{LEGEND_SIZE, text, text_size};

/// What a legend entry shows before its label.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Mark {
    /// A filled circle.
    Dot(RGBColor),
    /// A filled square.
    Square(RGBColor),
    /// A filled circle with a vertical whisker (median and percentile range).
    Whisker(RGBColor),
    /// An open circle.
    Ring(RGBColor),
    /// A cross (x).
    Cross(RGBColor),
    /// A line of the given width (px).
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A translucent filled box with an outline (an area).
    Area(RGBColor),
    /// A filled box (a histogram bar).
    Bar(RGBColor),
    /// Nothing: the label alone.
    None,
}

/// One legend entry: a mark and its label.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LegendItem {
    /// What is drawn before the label.
    pub mark: Mark,
    /// The label.
    pub label: String,
}

impl LegendItem {
    /// A legend entry.
    pub fn new(mark: Mark, label: impl Into<String>) -> Self {
        Self {
            mark,
            label: label.into(),
        }
    }
}

const MARK_W: i32 = 30;
const ITEM_GAP: i32 = 26;
const ROW_H: i32 = 26;

fn legend_rows(items: &[LegendItem], width: u32) -> Vec<Vec<(usize, i32)>> {
    let style = text(LEGEND_SIZE);
    let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
    let mut used = 0;
    for (i, it) in items.iter().enumerate() {
        let w = MARK_W + 6 + text_size(&it.label, &style).0 as i32;
        if rows.is_empty() || (used + ITEM_GAP + w > width as i32 - 20 && used > 0) {
            rows.push(Vec::new());
            used = 0;
        } else if used > 0 {
            used += ITEM_GAP;
        }
        rows.last_mut().expect("a row").push((i, w));
        used += w;
    }
    rows
}

/// The height (px) a legend strip of `items` takes in an area `width` px wide.
pub(crate) fn legend_height(items: &[LegendItem], width: u32) -> u32 {
    let n = legend_rows(items, width).len() as u32;
    if n == 0 { 0 } else { n * ROW_H as u32 + 12 }
}

/// Draws `items` as a legend strip at the top of `area`, in centred rows that wrap at the
/// area's width, and returns the area below it.
pub(crate) fn draw_legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[LegendItem],
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let h = legend_height(items, w);
    if h == 0 {
        return Ok(area.clone());
    }
    let (strip, rest) = area.split_vertically(h);
    let style = text(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in legend_rows(items, w).iter().enumerate() {
        let total: i32 =
            row.iter().map(|(_, w)| *w).sum::<i32>() + ITEM_GAP * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let y = 6 + r as i32 * ROW_H + ROW_H / 2;
        for &(i, iw) in row {
            draw_mark(&strip, items[i].mark, (x, y))?;
            strip.draw_text(&items[i].label, &style, (x + MARK_W + 6, y))?;
            x += iw + ITEM_GAP;
        }
    }
    Ok(rest)
}

/// Draws a legend mark whose left end is at `(x, y)` (pixels in `area`), `MARK_W` px wide.
fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mark: Mark,
    (x, y): (i32, i32),
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let c = (x + MARK_W / 2, y);
    match mark {
        Mark::Dot(col) => area.draw(&Circle::new(c, 6, col.filled()))?,
        Mark::Square(col) => area.draw(&Rectangle::new(
            [(c.0 - 6, c.1 - 6), (c.0 + 6, c.1 + 6)],
            col.filled(),
        ))?,
        Mark::Whisker(col) => {
            area.draw(&PathElement::new(
                vec![(c.0, c.1 - 11), (c.0, c.1 + 11)],
                col.stroke_width(2),
            ))?;
            area.draw(&Circle::new(c, 5, col.filled()))?;
        }
        Mark::Ring(col) => area.draw(&Circle::new(c, 7, col.stroke_width(2)))?,
        Mark::Cross(col) => {
            area.draw(&Cross::new(c, 6, col.stroke_width(2)))?;
        }
        Mark::Line(col, w) => area.draw(&PathElement::new(
            vec![(x, y), (x + MARK_W, y)],
            col.stroke_width(w),
        ))?,
        Mark::Dashed(col) => {
            for k in 0..3 {
                let x0 = x + k * 11;
                area.draw(&PathElement::new(
                    vec![(x0, y), (x0 + 7, y)],
                    col.stroke_width(2),
                ))?;
            }
        }
        Mark::Area(col) => {
            area.draw(&Rectangle::new(
                [(x + 2, y - 8), (x + MARK_W - 2, y + 8)],
                col.mix(0.3).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x + 2, y - 8), (x + MARK_W - 2, y + 8)],
                col.stroke_width(2),
            ))?;
        }
        Mark::Bar(col) => area.draw(&Rectangle::new(
            [(x + 4, y - 8), (x + MARK_W - 4, y + 8)],
            col.filled(),
        ))?,
        Mark::None => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_legend_wraps_into_rows_of_26_px() {
        assert_eq!(legend_height(&[], 1000), 0);
        let one = [LegendItem::new(Mark::Dot(BLACK), "a")];
        // One row and the strip's 12 px of padding.
        assert_eq!(legend_height(&one, 1000), ROW_H as u32 + 12);
        // An entry is at least its 30 px mark and a 6 px gap wide; a 60 px strip leaves 40 px,
        // so no two fit a row.
        let three = vec![LegendItem::new(Mark::Dot(BLACK), "a"); 3];
        assert_eq!(legend_height(&three, 60), 3 * ROW_H as u32 + 12);
    }
}
