//! CI regression of the whole study: reruns the reduced study (experiments/ci/paper.json:
//! every stage of reproduce-paper on the real models, with a smaller swarm and fewer Monte
//! Carlo sets) into a temporary folder and compares its ANOVA F values, hull areas and
//! identified parameters with results/golden/ci.json, within the tolerances recorded there
//! (see results/golden/README.md). A deliberate change to the model or the solver shows up
//! here as a failure listing every number that moved; regenerate the file with
//! `cargo xtask reproduce-paper --experiment experiments/ci/paper.json --update-golden`.
//!
//! Beyond that comparison, it checks the run's outputs against each other, with numbers it
//! computes itself: the ANOVA against the balanced two-way decomposition of the run's bundle
//! means, the repeated-measures F values (the sets as subjects) against the textbook
//! term x set decomposition of the same means, each hull area against the convex hull of the
//! run's pattern points, the residual
//! variance against the reported RMSE, and the identified moduli and radius against the
//! synthetic truth the strains were made from.

use std::path::Path;
use std::process::Command;

#[test]
fn the_reduced_study_matches_its_golden_numbers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = std::env::temp_dir().join(format!("extensor-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args([
            "reproduce-paper",
            "--experiment",
            "experiments/ci/paper.json",
            "--check-golden",
            "--out",
        ])
        .arg(&out)
        .current_dir(root)
        .output()
        .expect("runs xtask");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "reproduce-paper --check-golden failed ({}):\n{stderr}",
        o.status
    );
    assert!(stderr.contains("golden check passed"), "{stderr}");
    for f in [
        "report.md",
        "identification.json",
        "identified_params.json",
        "stats/anova.json",
        "stats/fiber_percentiles.parquet",
        "montecarlo/fiber_forces.parquet",
        "montecarlo/bundle_means.parquet",
        "feasible/points.parquet",
        "feasible/areas.json",
        "figures/strain_fit.png",
        "figures/fiber_forces.png",
        "figures/feasible_tendon.png",
        "figures/feasible_fingertip.png",
        "validation/quantities.parquet",
        "validation/summary.json",
        "validation/model_vs_cadaver.png",
        "variants/full_p1/montecarlo/bundle_means.parquet",
        "variants/full_p1/stats/anova.json",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    // The validation ran on both models and their P1 variants with the identified parameters
    // and is in the report.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## Validation against cadaver experiments")
            && report.contains("validation/model_vs_cadaver.png"),
        "report.md has no validation section"
    );
    assert!(
        report.contains("## The study with a structure it left out")
            && report.contains("full_p1: F"),
        "report.md has no section on the P1 variant's ANOVA"
    );
    let validation: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("validation/summary.json")).unwrap(),
    )
    .unwrap();
    let models: Vec<&str> = validation["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["model"].as_str().unwrap())
        .collect();
    assert_eq!(models, ["full", "trivial", "full_p1", "trivial_p1"]);
    assert!(
        validation["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|i| i["role"] == "params"
                && i["path"]
                    .as_str()
                    .unwrap()
                    .ends_with("identified_params.json")),
        "the validation uses the identified parameters"
    );
    // Each identified parameter comes with a standard error, and their correlations form a
    // correlation matrix: symmetric, 1 on the diagonal, every entry in [-1, 1].
    let id: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("identification.json")).unwrap())
            .unwrap();
    let params = id["parameters"].as_array().unwrap();
    for p in params {
        let se = p["standard_error"].as_f64().unwrap_or(f64::NAN);
        assert!(se.is_finite() && se > 0.0, "{p}");
    }
    let u = &id["uncertainty"];
    let corr = u["correlation"].as_array().unwrap();
    assert_eq!(corr.len(), params.len());
    for (k, row) in corr.iter().enumerate() {
        for (l, v) in row.as_array().unwrap().iter().enumerate() {
            let v = v.as_f64().unwrap();
            let t = corr[l][k].as_f64().unwrap();
            assert!(
                v.abs() <= 1.0 + 1e-12 && (v - t).abs() <= 1e-12,
                "({k}, {l}): {v} vs {t}"
            );
            if k == l {
                assert_eq!(v, 1.0);
            }
        }
    }
    assert_eq!(
        u["degrees_of_freedom"].as_u64(),
        Some(id["data"]["rows"].as_u64().unwrap() - params.len() as u64)
    );
    // The standard errors are the fit's: s^2 = sum r^2 / (rows - parameters) is the reported
    // RMSE's square times rows / (rows - parameters) (the rows weigh alike).
    let rows = id["data"]["rows"].as_f64().unwrap();
    let rmse = id["rmse"].as_f64().unwrap();
    let s2 = u["residual_variance"].as_f64().unwrap();
    let want = rmse * rmse * rows / (rows - params.len() as f64);
    assert!((s2 - want).abs() <= 1e-9 * want, "s^2 {s2} vs {want}");
    // The strains are synthetic, made by data/strains/synthetic_truth.json: the fit recovers
    // its moduli and pulley radius to 1e-6 relative (its RMSE is the solver's floor).
    for (name, truth) in [
        ("E(extensor_medial_band)", 90.0),
        ("E(ulnar_lateral_band+radial_lateral_band)", 78.6),
        ("E(terminal_tendon)", 130.0),
        ("r(b)", 2.5),
    ] {
        let p = params.iter().find(|p| p["name"] == name).expect(name);
        let v = p["value"].as_f64().unwrap();
        assert!((v - truth).abs() <= 1e-6 * truth, "{name}: {v} vs {truth}");
    }
    // The ANOVA is the two-way decomposition of the run's own bundle means, recomputed here
    // from montecarlo/bundle_means.parquet by the balanced design's formulas.
    let anova: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stats/anova.json")).unwrap())
            .unwrap();
    let means = bundle_means(&out.join("montecarlo/bundle_means.parquet"));
    let loads: std::collections::BTreeSet<u64> = means.iter().map(|m| m.2.to_bits()).collect();
    assert_eq!(loads.len(), 2, "the study's two loads");
    for load in loads.into_iter().map(f64::from_bits) {
        let at: Vec<(&str, &str, f64)> = means
            .iter()
            .filter(|m| m.2 == load)
            .map(|m| (m.0.as_str(), m.1.as_str(), m.3))
            .collect();
        let expected = decompose(&at);
        for (term, df, ss) in expected {
            let row = anova["rows"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["load_n"].as_f64() == Some(load) && r["term"] == term)
                .unwrap_or_else(|| panic!("anova.json has no {term} at {load} N"));
            assert_eq!(row["df"].as_f64(), Some(df), "{term} at {load} N");
            let got = row["sum_sq"].as_f64().unwrap();
            assert!(
                (got - ss).abs() <= 1e-9 * ss,
                "{term} at {load} N: SS {got} vs {ss} recomputed"
            );
            let ms = row["mean_sq"].as_f64().unwrap();
            assert!(
                (ms - ss / df).abs() <= 1e-9 * ms,
                "{term} at {load} N: MS {ms}"
            );
        }
        let ms_e = expected[3].2 / expected[3].1;
        for (term, df, ss) in &expected[..3] {
            let row = anova["rows"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["load_n"].as_f64() == Some(load) && r["term"] == *term)
                .unwrap();
            let f = row["f"].as_f64().unwrap();
            let want = ss / df / ms_e;
            assert!(
                (f - want).abs() <= 1e-9 * want,
                "{term} at {load} N: F {f} vs {want}"
            );
            let p = row["p"].as_f64().unwrap();
            assert!(p > 0.0 && p < 1.0, "{term} at {load} N: p {p}");
        }
    }
    // The repeated-measures ANOVA with the sets as subjects: each term's F against its
    // interaction with the sets, recomputed here from the set, level and cell means
    // (SS_AxS = b sum (y_is - y_i - y_s + y)^2, ...), which the library does not use (it
    // works from orthonormal contrasts); its strata add up to the study's residual.
    let rm: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("stats/repeated_measures.json")).unwrap(),
    )
    .unwrap();
    let by_set = set_bundle_means(&out.join("montecarlo/bundle_means.parquet"));
    for load in [2.9, 5.9] {
        let at: Vec<&(u64, String, String, f64, f64)> =
            by_set.iter().filter(|m| m.3 == load).collect();
        let (errors, subject_ss) = within_errors(&at);
        let between: Vec<(&str, &str, f64)> = at
            .iter()
            .map(|m| (m.1.as_str(), m.2.as_str(), m.4))
            .collect();
        let effects = decompose(&between);
        let pooled: f64 = subject_ss + errors.iter().map(|e| e.2).sum::<f64>();
        assert!(
            (pooled - effects[3].2).abs() <= 1e-9 * effects[3].2,
            "{load} N: strata {pooled} vs the study's residual {}",
            effects[3].2
        );
        for ((term, df, ss), (eterm, edf, ess)) in effects[..3].iter().zip(errors) {
            assert_eq!(*term, eterm);
            let row = rm["terms"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["load_n"].as_f64() == Some(load) && r["term"] == *term)
                .unwrap_or_else(|| panic!("repeated_measures.json has no {term} at {load} N"));
            assert_eq!(row["error_df"].as_f64(), Some(edf), "{term} at {load} N");
            let want = (ss / df) / (ess / edf);
            let f = row["f"].as_f64().unwrap();
            assert!(
                (f - want).abs() <= 1e-9 * want,
                "{term} at {load} N: repeated-measures F {f} vs {want} recomputed"
            );
            let eps = row["gg_epsilon"].as_f64().unwrap();
            assert!(eps >= 1.0 / df - 1e-12 && eps <= 1.0, "{term}: GG {eps}");
        }
    }
    // Each hull area is the area of the convex hull of its record's 16 pattern points in
    // feasible/points.parquet, recomputed here (monotone chain and shoelace).
    let areas: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("feasible/areas.json")).unwrap())
            .unwrap();
    let points = pattern_points(&out.join("feasible/points.parquet"));
    let records = areas["records"].as_array().unwrap();
    assert!(!records.is_empty());
    for r in records {
        let key = (
            r["model"].as_str().unwrap().to_string(),
            r["posture"].as_str().unwrap().to_string(),
            r["load_n"].as_f64().unwrap().to_bits(),
        );
        let pts = &points[&key];
        assert_eq!(
            pts.len(),
            16,
            "{key:?}: 2^4 patterns of the study's muscles"
        );
        for (which, area_key) in [(0, "tendon_area_n2"), (1, "fingertip_area_n2")] {
            let plane: Vec<[f64; 2]> = pts.iter().map(|p| p[which]).collect();
            let want = hull_area(&plane);
            let got = r[area_key].as_f64().unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "{key:?} {area_key}: {got} vs {want} recomputed"
            );
        }
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| standard error |"), "{report}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A Parquet table, read whole, its columns by name.
struct Columns(polars::prelude::DataFrame);

impl Columns {
    fn read(path: &Path) -> Columns {
        use polars::prelude::*;
        Columns(
            ParquetReader::new(std::fs::File::open(path).unwrap())
                .finish()
                .unwrap(),
        )
    }

    /// Column `c` as text, every row present.
    fn strings(&self, c: &str) -> Vec<String> {
        use polars::prelude::*;
        let col = self.0.column(c).unwrap().cast(&DataType::String).unwrap();
        col.str()
            .unwrap()
            .iter()
            .map(|s| s.expect("no missing labels").to_string())
            .collect()
    }

    /// Column `c` as numbers, every row present.
    fn floats(&self, c: &str) -> Vec<f64> {
        use polars::prelude::*;
        let col = self.0.column(c).unwrap().cast(&DataType::Float64).unwrap();
        col.f64()
            .unwrap()
            .iter()
            .map(|v| v.expect("no missing values"))
            .collect()
    }
}

/// (bundle, posture, load N, mean force N) rows of a bundle_means.parquet.
fn bundle_means(path: &Path) -> Vec<(String, String, f64, f64)> {
    let table = Columns::read(path);
    let strings = |c: &str| table.strings(c);
    let floats = |c: &str| table.floats(c);
    let (b, p, l, f) = (
        strings("bundle"),
        strings("posture"),
        floats("load_n"),
        floats("mean_force_n"),
    );
    (0..table.0.height())
        .map(|i| (b[i].clone(), p[i].clone(), l[i], f[i]))
        .collect()
}

/// (set, bundle, posture, load N, mean force N) rows of a bundle_means.parquet.
fn set_bundle_means(path: &Path) -> Vec<(u64, String, String, f64, f64)> {
    let table = Columns::read(path);
    let (s, b, p, l, f) = (
        table.floats("set_id"),
        table.strings("bundle"),
        table.strings("posture"),
        table.floats("load_n"),
        table.floats("mean_force_n"),
    );
    (0..table.0.height())
        .map(|i| (s[i] as u64, b[i].clone(), p[i].clone(), l[i], f[i]))
        .collect()
}

/// The term x subject error terms of (set, bundle, posture, _, y) rows, one per set and
/// cell: (term, df, SS) for bundle x set, posture x set and bundle:posture x set, from the
/// means of each set, level, set x level, cell and the grand mean; and the between-set SS.
fn within_errors(
    rows: &[&(u64, String, String, f64, f64)],
) -> ([(&'static str, f64, f64); 3], f64) {
    use std::collections::BTreeMap;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut groups: BTreeMap<(u8, String), Vec<f64>> = BTreeMap::new();
    for r in rows {
        let (s, a, b) = (r.0.to_string(), r.1.clone(), r.2.clone());
        for key in [
            (0, s.clone()),
            (1, a.clone()),
            (2, b.clone()),
            (3, format!("{s}|{a}")),
            (4, format!("{s}|{b}")),
            (5, format!("{a}|{b}")),
        ] {
            groups.entry(key).or_default().push(r.4);
        }
    }
    let m: BTreeMap<(u8, String), f64> = groups.iter().map(|(k, v)| (k.clone(), mean(v))).collect();
    let count = |kind: u8| groups.keys().filter(|k| k.0 == kind).count() as f64;
    let (n, na, nb) = (count(0), count(1), count(2));
    let g = mean(&rows.iter().map(|r| r.4).collect::<Vec<_>>());
    let at = |kind: u8, k: String| m[&(kind, k)];
    let (mut ss_as, mut ss_bs, mut ss_abs) = (0.0, 0.0, 0.0);
    for r in rows {
        let (s, a, b) = (r.0.to_string(), r.1.clone(), r.2.clone());
        let (ys, ya, yb) = (at(0, s.clone()), at(1, a.clone()), at(2, b.clone()));
        let (ysa, ysb, yab) = (
            at(3, format!("{s}|{a}")),
            at(4, format!("{s}|{b}")),
            at(5, format!("{a}|{b}")),
        );
        // Summed over every row, each (set, bundle) term comes once per posture: that is
        // the factor b of SS_AxS = b sum_is (...)^2 (and a of SS_BxS).
        ss_as += (ysa - ya - ys + g).powi(2);
        ss_bs += (ysb - yb - ys + g).powi(2);
        ss_abs += (r.4 - yab - ysa - ysb + ya + yb + ys - g).powi(2);
    }
    let subject_ss = na
        * nb
        * m.iter()
            .filter(|(k, _)| k.0 == 0)
            .map(|(_, v)| (v - g).powi(2))
            .sum::<f64>();
    (
        [
            ("bundle", (na - 1.0) * (n - 1.0), ss_as),
            ("posture", (nb - 1.0) * (n - 1.0), ss_bs),
            (
                "bundle:posture",
                (na - 1.0) * (nb - 1.0) * (n - 1.0),
                ss_abs,
            ),
        ],
        subject_ss,
    )
}

/// The balanced two-way decomposition of (a, b, y) rows: (term, df, SS) of A, B, A:B and
/// the residual, from the grand, level and cell means (every cell must hold n rows).
fn decompose(rows: &[(&str, &str, f64)]) -> [(&'static str, f64, f64); 4] {
    use std::collections::BTreeMap;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut by_a: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut by_b: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut cells: BTreeMap<(&str, &str), Vec<f64>> = BTreeMap::new();
    for &(a, b, y) in rows {
        by_a.entry(a).or_default().push(y);
        by_b.entry(b).or_default().push(y);
        cells.entry((a, b)).or_default().push(y);
    }
    let (na, nb) = (by_a.len() as f64, by_b.len() as f64);
    let n = rows.len() as f64 / (na * nb);
    assert!(cells.len() == by_a.len() * by_b.len() && cells.values().all(|c| c.len() as f64 == n));
    let all: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let g = mean(&all);
    let ma: BTreeMap<&str, f64> = by_a.iter().map(|(k, v)| (*k, mean(v))).collect();
    let mb: BTreeMap<&str, f64> = by_b.iter().map(|(k, v)| (*k, mean(v))).collect();
    let ss_a = nb * n * ma.values().map(|m| (m - g).powi(2)).sum::<f64>();
    let ss_b = na * n * mb.values().map(|m| (m - g).powi(2)).sum::<f64>();
    let mut ss_ab = 0.0;
    let mut ss_e = 0.0;
    for ((a, b), v) in &cells {
        let c = mean(v);
        ss_ab += n * (c - ma[a] - mb[b] + g).powi(2);
        ss_e += v.iter().map(|y| (y - c).powi(2)).sum::<f64>();
    }
    [
        ("bundle", na - 1.0, ss_a),
        ("posture", nb - 1.0, ss_b),
        ("bundle:posture", (na - 1.0) * (nb - 1.0), ss_ab),
        ("residual", na * nb * (n - 1.0), ss_e),
    ]
}

/// (model, posture, load N bits) -> each pattern's [tendon (medial, terminal) N, fingertip
/// sagittal (x, y) N] points of a feasible points.parquet.
#[allow(clippy::type_complexity)]
fn pattern_points(
    path: &Path,
) -> std::collections::BTreeMap<(String, String, u64), Vec<[[f64; 2]; 2]>> {
    let table = Columns::read(path);
    let strings = |c: &str| table.strings(c);
    let floats = |c: &str| table.floats(c);
    let (model, posture, load) = (strings("model"), strings("posture"), floats("load_n"));
    let (m, t) = (floats("medial_n"), floats("terminal_n"));
    let (x, y) = (floats("tip_sagittal_x_n"), floats("tip_sagittal_y_n"));
    let mut out: std::collections::BTreeMap<_, Vec<_>> = std::collections::BTreeMap::new();
    for i in 0..table.0.height() {
        out.entry((model[i].clone(), posture[i].clone(), load[i].to_bits()))
            .or_default()
            .push([[m[i], t[i]], [x[i], y[i]]]);
    }
    out
}

/// Area of the convex hull of `points` (Andrew's monotone chain, then the shoelace formula).
fn hull_area(points: &[[f64; 2]]) -> f64 {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return 0.0;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let o = hull[0];
    (1..hull.len() - 1)
        .map(|k| cross(o, hull[k], hull[k + 1]))
        .sum::<f64>()
        / 2.0
}
