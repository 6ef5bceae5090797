//! The robustness stage: its ranges, a small run, its summary file.

use extensor_model::SolverOptions;
use extensor_model::network::{Model, Params};
use extensor_model::skeleton::PostureFile;
use extensor_montecarlo::{Geometry, MonteCarloExperiment, Study};
use extensor_study::files::{read_result, write_result};
use extensor_study::robustness::{RangeName, RobustnessExperiment, RobustnessSummary, robustness};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The ranges print as the summary names them and parse back.
#[test]
fn ranges_print_and_parse_by_their_names() {
    for (r, name) in [
        (RangeName::Study, "study"),
        (RangeName::Wider(2.0), "2x wider"),
        (RangeName::Wider(1.5), "1.5x wider"),
    ] {
        assert_eq!(r.to_string(), name);
        assert_eq!(name.parse::<RangeName>().unwrap(), r);
    }
    assert!("wider".parse::<RangeName>().is_err());
}

/// Counts out of range are refused naming the key.
#[test]
fn bad_counts_are_named() {
    for (exp, key) in [
        (RobustnessExperiment { sets: 0, wide: 2.0 }, "sets"),
        (RobustnessExperiment { sets: 3, wide: 0.5 }, "wide"),
        (
            RobustnessExperiment {
                sets: 3,
                wide: f64::NAN,
            },
            "wide",
        ),
    ] {
        let e = exp.check().unwrap_err().to_string();
        assert!(e.starts_with(key), "{e}");
    }
}

/// One set of the full model in the CI experiment's two postures at one load, in the
/// study's ranges and in ranges twice as wide: every solve converges, and the summary
/// round-trips (written, read back, equal) with its booleans and nulls as JSON's.
#[test]
fn a_small_run_converges_and_its_summary_round_trips() {
    let text = std::fs::read_to_string(root().join("experiments/ci/montecarlo.json")).unwrap();
    let mut mc = MonteCarloExperiment::parse(&text, "experiments/ci/montecarlo.json").unwrap();
    mc.postures.truncate(2);
    mc.loads_n.truncate(1);
    mc.sets = 1;
    let model = Model::load(&root().join("data/models/full.json")).unwrap();
    let file = PostureFile::read(&root().join("data/postures.json")).unwrap();
    let postures = mc
        .postures
        .iter()
        .map(|p| (p.clone(), file.resolve(p).unwrap()))
        .collect();
    let study = Study::new(
        model,
        Params::none(),
        mc,
        postures,
        SolverOptions::default(),
        Geometry::Morphed,
    )
    .unwrap();
    let exp = RobustnessExperiment { sets: 1, wide: 2.0 };
    let r = robustness(&study, &exp, &|_, _| {}).unwrap();
    assert_eq!(r.ranges.len(), 2);
    for g in &r.ranges {
        assert_eq!(g.solves.len(), 2, "{:?}", g.refused);
        assert!(g.solves.iter().all(|s| s.converged && s.reason.is_none()));
    }
    let s = r.summary(
        vec![extensor_study::files::InputFile::of_text(
            "model", "full", "{}",
        )],
        1.5,
        extensor_study::files::Provenance {
            git_revision: "test".into(),
            command: "test".into(),
            lesions: Vec::new(),
        },
    );
    assert_eq!(s.groups[1].range, RangeName::Wider(2.0));
    assert_eq!(s.groups[0].converged, 2);
    let d = std::env::temp_dir().join(format!("extensor-robustness-{}", std::process::id()));
    let p = d.join("summary.json");
    write_result(&p, &s).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("\"range\": \"2x wider\""), "{text}");
    assert!(text.contains("\"geometry\": \"morphed\""), "{text}");
    let back: RobustnessSummary = read_result(&p).unwrap();
    assert_eq!(back, s);
    std::fs::remove_dir_all(d).unwrap();
}
