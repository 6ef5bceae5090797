//! Writing a picture: [`render`] draws one [`Figure`] to both `STEM.svg` and `STEM.png`,
//! atomically.

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::text::fonts;

/// A figure: something that draws itself on any plotters backend. [`render`] calls
/// [`Figure::draw`] once on an SVG backend and once on a bitmap backend.
pub trait Figure {
    /// Draws the figure on `root` (already filled white; `present` is called by [`render`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Box<dyn Error>>
    where
        DB::ErrorType: 'static;
}

/// Renders `figure` to `STEM.svg` and `STEM.png`, both `size` = (width, height) px.
///
/// `stem` is the output path without extension (a dot in its name is kept: `a/fig.v2` gives
/// `a/fig.v2.svg`). Each image is first drawn to a temporary file in the same folder,
/// `.NAME.PID.tmp.svg` and `.NAME.PID.tmp.png`, and both are renamed into place only after both
/// drew successfully; on any failure the temporary files are removed, so no half-written
/// figure is left behind. The folder must exist. Errors name the file concerned.
pub fn render<F: Figure + ?Sized>(
    stem: &Path,
    size: (u32, u32),
    figure: &F,
) -> Result<(), Box<dyn Error>> {
    let name = stem
        .file_name()
        .ok_or_else(|| format!("{}: a figure needs a file name", stem.display()))?
        .to_string_lossy()
        .into_owned();
    let dir = match stem.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let pid = std::process::id();
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let tmp_svg = dir.join(format!(".{name}.{pid}.tmp.svg"));
    let tmp_png = dir.join(format!(".{name}.{pid}.tmp.png"));
    let size = (size.0.max(1), size.1.max(1));
    fonts().map_err(|e| format!("{}: {e}", svg.display()))?;
    let result = (|| -> Result<(), Box<dyn Error>> {
        draw_to(SVGBackend::new(&tmp_svg, size).into_drawing_area(), figure)
            .map_err(|e| format!("{}: {e}", svg.display()))?;
        draw_to(
            BitMapBackend::new(&tmp_png, size).into_drawing_area(),
            figure,
        )
        .map_err(|e| format!("{}: {e}", png.display()))?;
        std::fs::rename(&tmp_svg, &svg).map_err(|e| format!("{}: {e}", svg.display()))?;
        std::fs::rename(&tmp_png, &png).map_err(|e| format!("{}: {e}", png.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp_svg);
        let _ = std::fs::remove_file(&tmp_png);
    }
    result
}

fn draw_to<DB: DrawingBackend, F: Figure + ?Sized>(
    root: DrawingArea<DB, Shift>,
    figure: &F,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    figure.draw(&root)?;
    root.present()?;
    Ok(())
}
