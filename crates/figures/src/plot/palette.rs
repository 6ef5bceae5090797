//! Every colour of the pictures and figures, by role, defined once: the bones, each tendon
//! and fibre bundle, the models `full` and `trivial`, measured against model, and the greys
//! of grids, references and notes. Colours are 8-bit sRGB.

use plotters::style::RGBColor;

/// The structures with a colour of their own, in legend order, with their colours.
///
/// Interosseous medial fibres are red (radial a deeper red than ulnar), extensor lateral
/// fibres blue (radial a deeper blue than ulnar); every other structure has a hue of its own.
pub(crate) const STRUCTURE_COLORS: [(&str, RGBColor); 20] = [
    (
        "radial_interosseous_medial_fibers",
        RADIAL_INTEROSSEOUS_MEDIAL,
    ),
    (
        "ulnar_interosseous_medial_fibers",
        ULNAR_INTEROSSEOUS_MEDIAL,
    ),
    ("radial_extensor_lateral_fibers", RADIAL_EXTENSOR_LATERAL),
    ("ulnar_extensor_lateral_fibers", ULNAR_EXTENSOR_LATERAL),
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
pub(crate) const FALLBACK_COLORS: [RGBColor; 5] = [
    RGBColor(0, 205, 205),
    RGBColor(120, 120, 0),
    RGBColor(255, 0, 255),
    RGBColor(160, 160, 160),
    RGBColor(255, 215, 120),
];

/// Radial interosseous medial fibres: deep red.
pub(crate) const RADIAL_INTEROSSEOUS_MEDIAL: RGBColor = RGBColor(200, 0, 0);
/// Ulnar interosseous medial fibres: light red.
pub(crate) const ULNAR_INTEROSSEOUS_MEDIAL: RGBColor = RGBColor(255, 90, 90);
/// Radial extensor lateral fibres: deep blue.
pub(crate) const RADIAL_EXTENSOR_LATERAL: RGBColor = RGBColor(0, 40, 210);
/// Ulnar extensor lateral fibres: light blue.
pub(crate) const ULNAR_EXTENSOR_LATERAL: RGBColor = RGBColor(70, 160, 255);
/// In a figure of the four fibre bundles, a structure that is none of them: mid grey.
pub(crate) const OTHER_STRUCTURE: RGBColor = RGBColor(120, 120, 120);

/// The four fibre bundles, by structure name.
pub(crate) const BUNDLES: [&str; 4] = [
    "radial_interosseous_medial_fibers",
    "ulnar_interosseous_medial_fibers",
    "radial_extensor_lateral_fibers",
    "ulnar_extensor_lateral_fibers",
];

/// Bone shafts and joint heads: fill (drawn translucent).
pub(crate) const BONE_FILL: RGBColor = RGBColor(225, 208, 170);
/// Bone shafts and joint heads: outline, and a bone drawn as a line (the distal phalanx in
/// the fingertip-force figure).
pub(crate) const BONE_LINE: RGBColor = RGBColor(125, 108, 78);
/// Bone labels.
pub(crate) const BONE_LABEL: RGBColor = RGBColor(70, 60, 40);
/// Pulleys: fill (drawn translucent).
pub(crate) const PULLEY_FILL: RGBColor = RGBColor(115, 120, 150);
/// Pulleys: outline.
pub(crate) const PULLEY_LINE: RGBColor = RGBColor(55, 60, 90);
/// Muscle ends, their arrows and lines of action.
pub const MUSCLE: RGBColor = RGBColor(60, 60, 60);

/// The `full` model (hood and both layers of intercrossing fibres): teal.
pub(crate) const MODEL_FULL: RGBColor = RGBColor(0, 128, 118);
/// The `trivial` model (nothing joins the lateral bands to the medial band): amber.
pub(crate) const MODEL_TRIVIAL: RGBColor = RGBColor(214, 110, 0);
/// A model that is neither `full` nor `trivial` nor a variant of one: purple.
pub(crate) const MODEL_OTHER: RGBColor = RGBColor(120, 60, 160);
/// How much darker than its base model a variant (`full_p1`, `trivial_p1`) is drawn
/// (0 = the same, 1 = black).
pub(crate) const VARIANT_DARKEN: f64 = 0.45;

/// What was measured on cadavers: the acceptance band.
pub(crate) const MEASURED_BAND: RGBColor = RGBColor(150, 150, 150);
/// What was measured on cadavers: the mean.
pub(crate) const MEASURED_MEAN: RGBColor = RGBColor(0, 0, 0);

/// The particle swarm's cost history.
pub(crate) const SWARM: RGBColor = RGBColor(31, 119, 180);
/// The local refinement's cost history.
pub(crate) const REFINE: RGBColor = RGBColor(230, 100, 0);

/// Colours of data groups that have no colour of their own (conditions, solver groups):
/// a qualitative palette (Tableau 10), used in turn.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Thin reference lines (identity line, zero axes).
pub(crate) const REFERENCE_GREY: RGBColor = RGBColor(110, 110, 110);
/// Grid lines.
pub(crate) const GRID_GREY: RGBColor = RGBColor(225, 225, 225);
/// Cells or items whose value is undefined (NaN).
pub(crate) const UNDEFINED_GREY: RGBColor = RGBColor(165, 165, 165);
/// Notes and small print.
pub(crate) const NOTE_GREY: RGBColor = RGBColor(90, 90, 90);

/// The colour a structure is drawn in: its own in [`STRUCTURE_COLORS`], else one of
/// [`FALLBACK_COLORS`] by a stable hash of the name.
pub(crate) fn structure_color(name: &str) -> RGBColor {
    if let Some((_, c)) = STRUCTURE_COLORS.iter().find(|(n, _)| *n == name) {
        return *c;
    }
    // FNV-1a: stable across runs and platforms.
    let h = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    FALLBACK_COLORS[(h % FALLBACK_COLORS.len() as u64) as usize]
}

/// Where a structure comes in a legend: the named ones first, in their order, then the
/// others by name.
pub fn legend_rank(name: &str) -> (usize, String) {
    let i = STRUCTURE_COLORS
        .iter()
        .position(|(n, _)| *n == name)
        .unwrap_or(STRUCTURE_COLORS.len());
    (i, name.to_string())
}

/// The colour of one of the four fibre bundles ([`BUNDLES`]), by structure name (the same as
/// [`structure_color`]); [`OTHER_STRUCTURE`] for any other name.
pub(crate) fn bundle_color(name: &str) -> RGBColor {
    if BUNDLES.contains(&name) {
        structure_color(name)
    } else {
        OTHER_STRUCTURE
    }
}

/// The colour of a model: [`MODEL_FULL`] and [`MODEL_TRIVIAL`], a variant of one (a name
/// that starts with `full_` or `trivial_`) darker by [`VARIANT_DARKEN`], else
/// [`MODEL_OTHER`].
pub(crate) fn model_color(name: &str) -> RGBColor {
    match name {
        "full" => MODEL_FULL,
        "trivial" => MODEL_TRIVIAL,
        _ if name.starts_with("full_") => darken(MODEL_FULL, VARIANT_DARKEN),
        _ if name.starts_with("trivial_") => darken(MODEL_TRIVIAL, VARIANT_DARKEN),
        _ => MODEL_OTHER,
    }
}

/// Colour number `i` of [`PALETTE`], cycling.
pub(crate) fn group_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// `c` mixed with white: `f` = 0 gives `c`, 1 gives white.
pub(crate) fn lighten(c: RGBColor, f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 + (255.0 - v as f64) * f).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// `c` mixed with black: `f` = 0 gives `c`, 1 gives black.
pub(crate) fn darken(c: RGBColor, f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 * (1.0 - f)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// The shade of `base` for load number `i` of `n` (loads in increasing order): the first load
/// (2.9 N in the study) light, the last (5.9 N) dark; a single load gets `base` itself.
pub(crate) fn load_shade(base: RGBColor, i: usize, n: usize) -> RGBColor {
    if n <= 1 {
        return base;
    }
    let t = i.min(n - 1) as f64 / (n - 1) as f64; // 0 = first (light), 1 = last (dark)
    if t < 0.5 {
        lighten(base, 0.45 * (1.0 - 2.0 * t))
    } else {
        darken(base, 0.35 * (2.0 * t - 1.0))
    }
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
    fn bundles_have_the_same_colour_in_pictures_and_figures() {
        for b in BUNDLES {
            assert_eq!(bundle_color(b), structure_color(b), "{b}");
        }
        assert_eq!(bundle_color("extensor_medial_band"), OTHER_STRUCTURE);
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
    fn shades_go_from_light_to_dark() {
        let b = RADIAL_INTEROSSEOUS_MEDIAL;
        let light = load_shade(b, 0, 2);
        let dark = load_shade(b, 1, 2);
        let sum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        assert!(sum(light) > sum(b) && sum(b) > sum(dark));
        assert_eq!(load_shade(b, 0, 1), b);
        assert_eq!(lighten(b, 1.0), RGBColor(255, 255, 255));
        assert_eq!(darken(b, 1.0), RGBColor(0, 0, 0));
    }

    #[test]
    fn models_have_their_own_colours() {
        assert_eq!(model_color("full"), MODEL_FULL);
        assert_eq!(model_color("trivial"), MODEL_TRIVIAL);
        assert_eq!(model_color("my_model"), MODEL_OTHER);
        // The variants are darker shades of their base model, and differ from each other.
        let sum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        let (full_p1, trivial_p1) = (model_color("full_p1"), model_color("trivial_p1"));
        assert_eq!(full_p1, darken(MODEL_FULL, VARIANT_DARKEN));
        assert!(sum(full_p1) < sum(MODEL_FULL) && sum(trivial_p1) < sum(MODEL_TRIVIAL));
        assert_ne!(full_p1, trivial_p1);
        assert_eq!(group_color(PALETTE.len() + 1), PALETTE[1]);
    }
}
