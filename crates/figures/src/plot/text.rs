//! The one font and its sizes, and text styles and measurement.
//!
//! Sizes are in pixels of the output image (the SVG uses the same pixel size as the PNG), for
//! a figure at its natural size; the model pictures scale them with their width (see
//! [`super::panels::Scale`]). Text uses the system's "sans-serif" font through plotters' `ttf`
//! feature (DejaVu Sans on Debian): fontconfig finds it, opened when the first picture needs
//! it ([`fonts`]), and the FreeType compiled into the binary reads it.

use plotters::prelude::*;

/// Font family of every text.
pub(crate) const FONT: &str = "sans-serif";
/// Font size of a figure's title (px).
pub(crate) const TITLE_SIZE: u32 = 32;
/// Font size of a panel's caption (px).
pub(crate) const CAPTION_SIZE: u32 = 21;
/// Font size of axis descriptions (px).
pub(crate) const LABEL_SIZE: u32 = 18;
/// Font size of tick labels (px).
pub(crate) const TICK_SIZE: u32 = 15;
/// Font size of legend entries and subtitle lines (px).
pub(crate) const LEGEND_SIZE: u32 = 16;
/// Font size of notes ("no data", small print) (px).
pub(crate) const NOTE_SIZE: u32 = 18;

/// Whether text can be drawn: fontconfig, which finds the font, is not linked but opened here
/// (the first call), so that commands that draw nothing do not load it. The error names the
/// library and the package that provides it.
pub fn fonts() -> Result<(), String> {
    fontconfig_sys::statics::LIB_RESULT
        .as_ref()
        .map(|_| ())
        .map_err(|e| {
            format!(
                "the figures' text needs fontconfig (libfontconfig.so.1; Debian package \
                 libfontconfig1) and a sans-serif font (fonts-dejavu-core), and the library \
                 could not be opened: {e}"
            )
        })
}

/// A text style of the font at `size` px, black.
pub fn text(size: impl Into<f64>) -> TextStyle<'static> {
    TextStyle::from((FONT, size.into()).into_font()).color(&BLACK)
}

/// A bold text style of the font at `size` px, black.
///
/// Built with `FontDesc::new`: in plotters 0.3.7 `FontDesc::style` changes the style name
/// but keeps the regular face's glyphs, so the bitmap would not be bold.
pub(crate) fn bold(size: impl Into<f64>) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::from(FONT),
        size.into(),
        FontStyle::Bold,
    ))
    .color(&BLACK)
}

/// An italic text style of the font at `size` px, black (built like [`bold`]).
pub(crate) fn italic(size: impl Into<f64>) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::from(FONT),
        size.into(),
        FontStyle::Italic,
    ))
    .color(&BLACK)
}

/// The size (px) that `s` takes in `style`, measured with the font (or estimated at 0.6 em
/// per character if the font cannot be loaded).
pub(crate) fn text_size(s: &str, style: &TextStyle) -> (u32, u32) {
    let estimate = || {
        let em = style.font.get_size();
        ((s.chars().count() as f64 * 0.6 * em) as u32, em as u32)
    };
    if fonts().is_err() {
        return estimate();
    }
    style.font.box_size(s).unwrap_or_else(|_| estimate())
}

/// `s`, cut with an ellipsis to fit `max` px in `style`.
pub fn fit(s: &str, max: u32, style: &TextStyle) -> String {
    if text_size(s, style).0 <= max {
        return s.to_string();
    }
    let mut chars: Vec<char> = s.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let t: String = chars.iter().collect::<String>() + "\u{2026}";
        if text_size(&t, style).0 <= max {
            return t;
        }
    }
    String::new()
}

/// A structure name for people: `ulnar_interosseous_medial_fibers` becomes
/// `ulnar interosseous medial fibres`.
pub(crate) fn structure_label(name: &str) -> String {
    name.replace('_', " ").replace("fibers", "fibres")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structure_names_read_as_words() {
        assert_eq!(
            structure_label("ulnar_extensor_lateral_fibers"),
            "ulnar extensor lateral fibres"
        );
    }

    #[test]
    fn a_text_too_wide_is_cut_with_an_ellipsis() {
        let st = text(TICK_SIZE);
        assert_eq!(fit("ab", 10_000, &st), "ab");
        let long = "a".repeat(200);
        let cut = fit(&long, 100, &st);
        assert!(
            cut.ends_with('\u{2026}') && text_size(&cut, &st).0 <= 100,
            "{cut}"
        );
    }
}
