//! Renders every figure from small synthetic inputs (also empty ones and ones with NaN) into
//! temporary folders and checks the files: both exist, the SVG names the title, the PNG is a
//! PNG of the SVG's size, no temporary file is left, and a failed render leaves nothing.

use std::path::{Path, PathBuf};

use crate::figures::feasible::{self, FeasibleFigure, FeasibleSet};
use crate::figures::fibers::{self, BundleStat, FiberFigure, FiberStat};
use crate::figures::robustness::{self, RobustnessFigure};
use crate::figures::sensitivity::{self, Heatmap};
use crate::figures::strain_fit::{self, FitPoint, StrainFit};
use crate::figures::validation::{self, Line, ModelMark, Panel, ValidationFigure};

/// A fresh, empty folder for one test, removed when the test ends.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("figs-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// The width and height in a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "PNG too short: {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// The width and height attributes of an SVG's root element.
fn svg_size(svg: &str) -> (u32, u32) {
    let start = svg.find("<svg").expect("an <svg element");
    let tag = &svg[start..start + svg[start..].find('>').unwrap()];
    let attr = |name: &str| -> u32 {
        let k = tag
            .find(&format!(" {name}=\""))
            .unwrap_or_else(|| panic!("no {name} in {tag}"));
        let rest = &tag[k + name.len() + 3..];
        rest[..rest.find('"').unwrap()].parse().unwrap()
    };
    (attr("width"), attr("height"))
}

/// Checks the two files of `stem` and that nothing else is in the folder; returns the size.
fn check(stem: &Path, title: &str) -> (u32, u32) {
    let svg = std::fs::read_to_string(stem.with_extension("svg")).expect("the SVG");
    let png = std::fs::read(stem.with_extension("png")).expect("the PNG");
    assert!(svg.len() > 400, "SVG too small: {} bytes", svg.len());
    assert!(png.len() > 1000, "PNG too small: {} bytes", png.len());
    assert!(
        svg.contains(title),
        "the SVG does not contain the title {title:?}"
    );
    let size = svg_size(&svg);
    assert_eq!(png_size(&png), size, "PNG and SVG sizes differ");
    assert!(size.0 >= 600 && size.1 >= 300, "implausible size {size:?}");
    let mut names: Vec<String> = std::fs::read_dir(stem.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.starts_with(&*stem.file_name().unwrap().to_string_lossy()) || n.starts_with('.')
        })
        .collect();
    names.sort();
    let base = stem.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(
        names,
        vec![format!("{base}.png"), format!("{base}.svg")],
        "stray files"
    );
    size
}

const BUNDLES: [&str; 4] = [
    "ulnar_interosseous_medial_fibers",
    "radial_interosseous_medial_fibers",
    "ulnar_extensor_lateral_fibers",
    "radial_extensor_lateral_fibers",
];

fn fit(title: &str) -> StrainFit {
    let mut points = Vec::new();
    for (i, s) in [
        "extensor_medial_band",
        "ulnar_lateral_band",
        "terminal_tendon",
    ]
    .iter()
    .enumerate()
    {
        for (j, c) in ["EDC", "all"].iter().enumerate() {
            let m = 0.005 + 0.01 * j as f64 + 0.002 * i as f64;
            points.push(FitPoint {
                structure: s.to_string(),
                condition: c.to_string(),
                measured: m,
                predicted: m * 1.1,
                sd: (j == 0).then_some(0.002),
            });
        }
    }
    StrainFit {
        title: title.into(),
        points,
        swarm_best_cost: vec![1e-2, 5e-3, 5e-3, 1e-3],
        refine_cost: vec![5e-4, 1e-4],
    }
}

fn fiber_figure(title: &str) -> FiberFigure {
    let postures = ["extension", "flexion"];
    let loads = [2.9, 5.9];
    let mut fibers = Vec::new();
    let mut bundle_means = Vec::new();
    for p in postures {
        for l in loads {
            for b in BUNDLES {
                for f in 1..=3 {
                    let m = 0.02 * f as f64 * l;
                    fibers.push(FiberStat {
                        posture: p.into(),
                        load_n: l,
                        structure: b.into(),
                        fiber: f,
                        p05_n: 0.5 * m,
                        median_n: m,
                        p95_n: 1.5 * m,
                    });
                }
                bundle_means.push(BundleStat {
                    posture: p.into(),
                    load_n: l,
                    bundle: b.into(),
                    p05_n: 0.03 * l,
                    mean_n: 0.04 * l,
                    p95_n: 0.05 * l,
                });
            }
        }
    }
    FiberFigure {
        title: title.into(),
        postures: postures.iter().map(|s| s.to_string()).collect(),
        loads_n: loads.to_vec(),
        bundles: BUNDLES.iter().map(|s| s.to_string()).collect(),
        fibers,
        bundle_means,
    }
}

fn feasible_figure(title: &str, fingertip: bool) -> FeasibleFigure {
    let mut sets = Vec::new();
    for p in ["extension", "flexion"] {
        for (k, m) in ["full", "trivial"].iter().enumerate() {
            for l in [2.9, 5.9] {
                let s = l * (1.0 + k as f64);
                let hull = vec![[0.0, 0.0], [s, 0.2 * s], [s, s], [0.1 * s, 0.8 * s]];
                let mut points = hull.clone();
                points.push([0.5 * s, 0.5 * s]);
                sets.push(FeasibleSet {
                    model: m.to_string(),
                    posture: p.into(),
                    load_n: l,
                    points,
                    hull,
                    full_loading: [s, s],
                });
            }
        }
    }
    FeasibleFigure {
        title: title.into(),
        x_label: "medial tendon force (N)".into(),
        y_label: "terminal tendon force (N)".into(),
        sets,
        postures: vec!["extension".into(), "flexion".into()],
        models: vec!["full".into(), "trivial".into()],
        loads_n: vec![2.9, 5.9],
        orientation: if fingertip {
            vec![
                ("extension".into(), [1.0, 0.0]),
                ("flexion".into(), [0.0, -1.0]),
            ]
        } else {
            Vec::new()
        },
    }
}

fn heatmap(title: &str) -> Heatmap {
    Heatmap {
        title: title.into(),
        outputs: vec![
            "strain.terminal_tendon".into(),
            "force.medial_tendon".into(),
        ],
        parameters: vec![
            "E.structure.extensor_medial_band".into(),
            "L0.structure.radial_lateral_band".into(),
            "radius.pulley_b".into(),
        ],
        values: vec![vec![0.5, -0.2, f64::NAN], vec![-1.5, 0.0, 0.1]],
    }
}

fn robustness_figure(title: &str) -> RobustnessFigure {
    RobustnessFigure {
        title: title.into(),
        groups: vec![
            (
                "study ranges".into(),
                vec![40, 41, 41, 45, 50],
                vec![1e-9, 3e-10, 1e-11, 2e-8, 5e-7],
                0,
            ),
            (
                "wide ranges".into(),
                vec![60, 80, 95],
                vec![1e-8, 1e-10, 4e-7],
                2,
            ),
        ],
    }
}

#[test]
fn strain_fit_renders() {
    let dir = scratch("fit");
    let stem = dir.join("strain_fit");
    strain_fit::draw(&stem, &fit("SYNTHETIC strain target")).unwrap();
    check(&stem, "SYNTHETIC strain target");
}

#[test]
fn fibers_render_1600_wide() {
    let dir = scratch("fibers");
    let stem = dir.join("fibers");
    fibers::draw(&stem, &fiber_figure("Fibre forces test")).unwrap();
    let (w, _) = check(&stem, "Fibre forces test");
    assert_eq!(w, 1600);
}

#[test]
fn feasible_sets_render_for_tendons_and_fingertip() {
    let dir = scratch("feasible");
    let stem = dir.join("tendon");
    feasible::draw(&stem, &feasible_figure("Tendon sets test", false)).unwrap();
    check(&stem, "Tendon sets test");
    let dir = scratch("feasible-tip");
    let stem = dir.join("fingertip");
    feasible::draw(&stem, &feasible_figure("Fingertip sets test", true)).unwrap();
    check(&stem, "Fingertip sets test");
    assert!(
        std::fs::read_to_string(stem.with_extension("svg"))
            .unwrap()
            .contains("\nP3\n")
    );
}

#[test]
fn heatmap_renders_and_caps_the_scale() {
    let dir = scratch("heatmap");
    let stem = dir.join("sensitivity");
    sensitivity::draw(&stem, &heatmap("Heat map test")).unwrap();
    check(&stem, "Heat map test");
    // 98th percentile of |0.5, 0.2, 1.5, 0, 0.1| by linear interpolation between ranks.
    let (cap, max) = sensitivity::color_cap(&heatmap("").values);
    assert_eq!(max, 1.5);
    assert!((cap - (0.5 + 0.92 * 1.0)).abs() < 1e-12, "{cap}");
    assert_eq!(sensitivity::color_cap(&[vec![f64::NAN]]), (1.0, 1.0));
    let white = sensitivity::diverging(0.0);
    assert!(white.0 > 240 && white.1 > 240 && white.2 > 240);
    let (red, blue) = (sensitivity::diverging(1.0), sensitivity::diverging(-1.0));
    assert!(red.0 > red.2 && blue.2 > blue.0);
}

#[test]
fn robustness_renders() {
    let dir = scratch("robustness");
    let stem = dir.join("robustness");
    robustness::draw(&stem, &robustness_figure("Robustness test")).unwrap();
    check(&stem, "Robustness test");
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    assert!(svg.contains("2 failed"), "failures are in the legend");
}

#[test]
fn empty_inputs_render_with_a_note() {
    let dir = scratch("empty");
    let stem = dir.join("fit");
    let e = StrainFit {
        title: "Empty fit".into(),
        points: vec![],
        swarm_best_cost: vec![],
        refine_cost: vec![],
    };
    strain_fit::draw(&stem, &e).unwrap();
    check(&stem, "Empty fit");
    assert!(
        std::fs::read_to_string(stem.with_extension("svg"))
            .unwrap()
            .contains("no cost recorded")
    );

    let stem = dir.join("fibers");
    let e = FiberFigure {
        title: "Empty fibres".into(),
        postures: vec![],
        loads_n: vec![],
        bundles: vec![],
        fibers: vec![],
        bundle_means: vec![],
    };
    fibers::draw(&stem, &e).unwrap();
    std::fs::remove_file(dir.join("fit.svg")).unwrap();
    std::fs::remove_file(dir.join("fit.png")).unwrap();
    check(&stem, "Empty fibres");
    // Postures given but no data.
    let mut e2 = e.clone();
    e2.postures = vec!["extension".into()];
    fibers::draw(&stem, &e2).unwrap();
    assert!(
        std::fs::read_to_string(stem.with_extension("svg"))
            .unwrap()
            .contains("no fibre forces")
    );
    std::fs::remove_file(dir.join("fibers.svg")).unwrap();
    std::fs::remove_file(dir.join("fibers.png")).unwrap();

    let stem = dir.join("feasible");
    let mut f = feasible_figure("Empty sets", true);
    f.sets.clear();
    feasible::draw(&stem, &f).unwrap();
    f.postures.clear();
    f.models.clear();
    feasible::draw(&stem, &f).unwrap();
    check(&stem, "Empty sets");
    std::fs::remove_file(dir.join("feasible.svg")).unwrap();
    std::fs::remove_file(dir.join("feasible.png")).unwrap();

    let stem = dir.join("heatmap");
    let h = Heatmap {
        title: "Empty heat map".into(),
        outputs: vec![],
        parameters: vec![],
        values: vec![],
    };
    sensitivity::draw(&stem, &h).unwrap();
    check(&stem, "Empty heat map");
    std::fs::remove_file(dir.join("heatmap.svg")).unwrap();
    std::fs::remove_file(dir.join("heatmap.png")).unwrap();

    let stem = dir.join("robustness");
    let r = RobustnessFigure {
        title: "Empty robustness".into(),
        groups: vec![],
    };
    robustness::draw(&stem, &r).unwrap();
    check(&stem, "Empty robustness");
    let r = RobustnessFigure {
        title: "Empty groups".into(),
        groups: vec![("none converged".into(), vec![], vec![], 5)],
    };
    robustness::draw(&stem, &r).unwrap();
    check(&stem, "Empty groups");
}

#[test]
fn non_finite_values_are_skipped() {
    let dir = scratch("nan");
    let nan = f64::NAN;
    let mut f = fit("NaN fit");
    f.points[0].measured = nan;
    f.points[1].predicted = f64::INFINITY;
    f.points[2].sd = Some(nan);
    f.swarm_best_cost = vec![nan, 0.0, -1.0, 1e-3];
    let stem = dir.join("fit");
    strain_fit::draw(&stem, &f).unwrap();
    // All points of one structure non-finite.
    for p in f
        .points
        .iter_mut()
        .filter(|p| p.structure == "terminal_tendon")
    {
        p.measured = nan;
    }
    strain_fit::draw(&stem, &f).unwrap();
    check(&stem, "NaN fit");

    let dir = scratch("nan-fibers");
    let mut g = fiber_figure("NaN fibres");
    g.fibers[0].median_n = nan;
    g.fibers[1].p05_n = nan;
    g.fibers[2].p95_n = f64::INFINITY;
    g.fibers[3].load_n = nan;
    g.bundle_means[0].mean_n = nan;
    g.loads_n.push(nan);
    // A structure that is none of the four bundles is drawn after them, in grey.
    let mut extra = g.fibers[5].clone();
    extra.structure = "mystery_fibers".into();
    g.fibers.push(extra);
    let stem = dir.join("fibers");
    fibers::draw(&stem, &g).unwrap();
    check(&stem, "NaN fibres");

    let dir = scratch("nan-feasible");
    let mut s = feasible_figure("NaN sets", true);
    s.sets[0].points[0] = [nan, 1.0];
    s.sets[0].hull[1] = [1.0, f64::INFINITY];
    s.sets[1].full_loading = [nan, nan];
    s.sets[2].hull.truncate(2);
    s.sets[3].hull.clear();
    s.orientation[0].1 = [nan, 0.0];
    s.orientation[1].1 = [0.0, 0.0];
    let stem = dir.join("feasible");
    feasible::draw(&stem, &s).unwrap();
    check(&stem, "NaN sets");

    let dir = scratch("nan-heatmap");
    let mut h = heatmap("NaN heat map");
    h.values = vec![vec![nan, nan], vec![]]; // ragged and all NaN
    let stem = dir.join("heatmap");
    sensitivity::draw(&stem, &h).unwrap();
    check(&stem, "NaN heat map");

    let dir = scratch("nan-robustness");
    let mut r = robustness_figure("NaN robustness");
    r.groups[0].2 = vec![nan, 0.0, -1.0, f64::INFINITY];
    r.groups[1].1 = vec![0, u32::MAX]; // extreme iteration counts
    let stem = dir.join("robustness");
    robustness::draw(&stem, &r).unwrap();
    check(&stem, "NaN robustness");
}

#[test]
fn a_failed_render_leaves_no_file() {
    // A folder that does not exist.
    let root = scratch("fail");
    let dir = root.join("does").join("not").join("exist");
    let stem = dir.join("fit");
    let err = strain_fit::draw(&stem, &fit("never"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("fit.svg"), "the error names the file: {err}");
    assert!(!dir.exists());

    // The SVG draws but the PNG cannot be written (its temporary name is taken by a folder):
    // the temporary SVG is removed and an older figure is left as it was.
    let dir = scratch("fail-png");
    let stem = dir.join("robustness");
    std::fs::write(dir.join("robustness.svg"), "old").unwrap();
    let blocker = dir.join(format!(".robustness.{}.tmp.png", std::process::id()));
    std::fs::create_dir(&blocker).unwrap();
    let err = robustness::draw(&stem, &robustness_figure("never"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("robustness.png"),
        "the error names the file: {err}"
    );
    std::fs::remove_dir(&blocker).unwrap();
    let names: Vec<String> = std::fs::read_dir(&*dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        vec!["robustness.svg".to_string()],
        "left behind: {names:?}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("robustness.svg")).unwrap(),
        "old"
    );

    // A stem without a file name.
    assert!(robustness::draw(Path::new("/"), &robustness_figure("x")).is_err());
}

#[test]
fn a_dot_in_the_stem_is_kept() {
    let dir = scratch("dots");
    let stem = dir.join("fig.v2");
    sensitivity::draw(&stem, &heatmap("Dotted")).unwrap();
    assert!(dir.join("fig.v2.svg").exists() && dir.join("fig.v2.png").exists());
}

fn validation_line(
    label: &str,
    unit: &str,
    band: (Option<f64>, Option<f64>),
    values: [Option<f64>; 2],
) -> Line {
    Line {
        label: label.into(),
        unit: unit.into(),
        cadaver_mean: band.0.zip(band.1).map(|(a, b)| 0.5 * (a + b)),
        band,
        models: ["full", "trivial"]
            .iter()
            .zip(values)
            .map(|(m, v)| ModelMark {
                model: m.to_string(),
                value: v,
                applies: v.is_some(),
            })
            .collect(),
    }
}

/// A panel per experiment, one chart per unit within it; open band ends, a band of one
/// value, a quantity that does not apply to one model and an empty panel all draw. The
/// numbers are made up.
#[test]
fn validation_renders_a_panel_per_experiment() {
    let dir = scratch("validation");
    let stem = dir.join("validation");
    let fig = ValidationFigure {
        title: "Models against cadavers".into(),
        panels: vec![
            Panel {
                caption: "slip forces".into(),
                lines: vec![
                    validation_line("r", "1", (Some(0.4), Some(0.8)), [Some(0.1), Some(0.0)]),
                    validation_line("fall", "1", (Some(-1.0), Some(-0.2)), [Some(0.05), None]),
                ],
            },
            Panel {
                caption: "stiffness".into(),
                lines: vec![
                    validation_line(
                        "fibres",
                        "N/mm",
                        (Some(10.0), Some(100.0)),
                        [Some(0.5), None],
                    ),
                    validation_line("EA", "N", (Some(1000.0), None), [Some(200.0), Some(200.0)]),
                ],
            },
            Panel {
                caption: "switch".into(),
                lines: vec![validation_line(
                    "reverses",
                    "1",
                    (Some(1.0), Some(1.0)),
                    [Some(1.0), Some(1.0)],
                )],
            },
            Panel {
                caption: "nothing".into(),
                lines: vec![],
            },
        ],
    };
    validation::draw(&stem, &fig).unwrap();
    check(&stem, "Models against cadavers");
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    for text in [
        "value (N/mm)",
        "value (N)",
        "fall (n/a: trivial)",
        "no quantity",
    ] {
        assert!(svg.contains(text), "the SVG should contain {text:?}");
    }
    let stem = dir.join("empty");
    validation::draw(
        &stem,
        &ValidationFigure {
            title: "No experiment".into(),
            panels: vec![],
        },
    )
    .unwrap();
    check(&stem, "No experiment");
}
