//! Colours of the structures and line widths of tensions.

use plotters::style::RGBColor;

/// The structures with a colour of their own, in legend order, with their colours.
///
/// Interosseous medial fibres are red (radial a deeper red than ulnar), extensor lateral
/// fibres blue (radial a deeper blue than ulnar); every other structure has a hue of its own.
pub const STRUCTURE_COLORS: [(&str, RGBColor); 20] = [
    ("radial_interosseous_medial_fibers", RGBColor(200, 0, 0)),
    ("ulnar_interosseous_medial_fibers", RGBColor(255, 90, 90)),
    ("radial_extensor_lateral_fibers", RGBColor(0, 40, 210)),
    ("ulnar_extensor_lateral_fibers", RGBColor(70, 160, 255)),
    ("extensor_medial_band", RGBColor(0, 150, 60)),
    ("medial_tendon", RGBColor(20, 85, 20)),
    ("radial_lateral_band", RGBColor(120, 0, 140)),
    ("ulnar_lateral_band", RGBColor(200, 90, 220)),
    ("terminal_tendon", RGBColor(136, 45, 23)),
    ("extensor_hood", RGBColor(243, 132, 0)),
    ("transverse_retinacular_ligament", RGBColor(141, 182, 0)),
    ("triangular_ligament", RGBColor(240, 120, 175)),
    ("fds", RGBColor(125, 125, 125)),
    ("fdp", RGBColor(20, 20, 20)),
    ("edc_tendon", RGBColor(0, 128, 128)),
    ("sagittal_band", RGBColor(220, 180, 0)),
    ("radial_interosseous_tendon", RGBColor(90, 70, 150)),
    ("ulnar_interosseous_tendon", RGBColor(160, 140, 215)),
    ("lumbrical_tendon", RGBColor(175, 150, 90)),
    ("oblique_retinacular_ligament", RGBColor(100, 69, 34)),
];

/// Colours for structures not in [`STRUCTURE_COLORS`], picked by a hash of the name so
/// that a name always gets the same one.
pub const FALLBACK_COLORS: [RGBColor; 5] = [
    RGBColor(0, 205, 205),
    RGBColor(120, 120, 0),
    RGBColor(255, 0, 255),
    RGBColor(160, 160, 160),
    RGBColor(255, 215, 120),
];

/// The colour a structure is drawn in.
pub fn structure_color(name: &str) -> RGBColor {
    if let Some((_, c)) = STRUCTURE_COLORS.iter().find(|(n, _)| *n == name) {
        return *c;
    }
    // FNV-1a: stable across runs and platforms.
    let h = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    FALLBACK_COLORS[(h % FALLBACK_COLORS.len() as u64) as usize]
}

/// Where a structure comes in the legend: the named ones first, in their order, then the
/// others by name.
pub fn legend_rank(name: &str) -> (usize, String) {
    let i = STRUCTURE_COLORS
        .iter()
        .position(|(n, _)| *n == name)
        .unwrap_or(STRUCTURE_COLORS.len());
    (i, name.to_string())
}

/// Widest line (px), for the largest tension.
pub const MAX_WIDTH: u32 = 9;

/// Line width (px) of an element under tension `t` when the largest is `t_max`: 1 px for a
/// slack element, growing with the square root of the tension to [`MAX_WIDTH`] at `t_max`
/// (so that fibres carrying a few percent of the largest tension stay visible).
pub fn tension_width(t: f64, t_max: f64) -> u32 {
    if !(t > 0.0 && t_max > 0.0) {
        return 1;
    }
    let f = (t / t_max).clamp(0.0, 1.0).sqrt();
    1 + (f * (MAX_WIDTH - 1) as f64).round() as u32
}

/// Tensions below this count as slack (N): the solver's residual tolerance, below which a
/// tension is not resolved.
pub const SLACK_N: f64 = 1e-6;

/// Whether an element counts as slack (drawn thin and faint).
pub fn is_slack(t: f64) -> bool {
    t.is_nan() || t < SLACK_N
}

/// A force with three significant digits, e.g. `2.90 N`, `0.0412 N`.
pub fn format_force(f: f64) -> String {
    if f == 0.0 {
        return "0 N".into();
    }
    if f.abs() < 1e-3 {
        return format!("{f:.1e} N");
    }
    let digits = (2 - f.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{f:.digits$} N")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibre_bundles_are_red_and_blue() {
        for s in [
            "radial_interosseous_medial_fibers",
            "ulnar_interosseous_medial_fibers",
        ] {
            let RGBColor(r, g, b) = structure_color(s);
            assert!(r > 150 && r >= g.max(b) + 100, "{s}: {r} {g} {b}");
        }
        for s in [
            "radial_extensor_lateral_fibers",
            "ulnar_extensor_lateral_fibers",
        ] {
            let RGBColor(r, g, b) = structure_color(s);
            assert!(b > 200 && b > r && b > g, "{s}: {r} {g} {b}");
        }
    }

    #[test]
    fn every_structure_has_a_distinct_colour() {
        let mut all: Vec<RGBColor> = STRUCTURE_COLORS.iter().map(|(_, c)| *c).collect();
        all.extend(FALLBACK_COLORS);
        for i in 0..all.len() {
            for j in i + 1..all.len() {
                let (a, b) = (all[i], all[j]);
                let d = (a.0 as i32 - b.0 as i32).abs()
                    + (a.1 as i32 - b.1 as i32).abs()
                    + (a.2 as i32 - b.2 as i32).abs();
                assert!(d >= 60, "colours {i} and {j} are too close: {a:?} {b:?}");
            }
        }
    }

    #[test]
    fn unknown_structures_get_a_stable_fallback() {
        let c = structure_color("some_new_ligament");
        assert!(FALLBACK_COLORS.contains(&c));
        assert_eq!(c, structure_color("some_new_ligament"));
        assert_eq!(structure_color("fdp"), RGBColor(20, 20, 20));
        assert!(legend_rank("fdp") < legend_rank("aaa_unknown"));
    }

    #[test]
    fn width_grows_with_tension() {
        assert_eq!(tension_width(0.0, 3.0), 1);
        assert_eq!(tension_width(3.0, 3.0), MAX_WIDTH);
        // A quarter of the largest tension gets half the extra width.
        assert_eq!(tension_width(0.75, 3.0), 1 + (MAX_WIDTH - 1) / 2);
        assert!(tension_width(0.1, 3.0) >= 2);
        assert_eq!(tension_width(1.0, 0.0), 1);
        assert!(is_slack(0.0) && is_slack(1e-12) && !is_slack(0.01));
        assert_eq!(format_force(2.9), "2.90 N");
        assert_eq!(format_force(0.04123), "0.0412 N");
        assert_eq!(format_force(123.4), "123 N");
        assert_eq!(format_force(0.000973), "9.7e-4 N");
    }
}
