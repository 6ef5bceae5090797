//! CI regression of the whole study: reruns the reduced study (experiments/ci/paper.json:
//! every stage of reproduce-paper on the real models, with a smaller swarm and fewer Monte
//! Carlo sets) into a temporary folder and compares its ANOVA F values, hull areas and
//! identified parameters with results/golden/ci.json, within the tolerances recorded there
//! (see results/golden/README.md). A deliberate change to the model or the solver shows up
//! here as a failure listing every number that moved; regenerate the file with
//! `cargo xtask reproduce-paper --experiment experiments/ci/paper.json --update-golden`.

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
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
