//! The Monte Carlo's and the identification's experiment files: every one the repository
//! ships reads, and an unknown key in any of them is rejected naming the file and the key.

use std::path::Path;

use extensor_identify::IdentifyExperiment;
use extensor_montecarlo::MonteCarloExperiment;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The text of `file` with `"bogus_key": 1` added at its top level.
fn with_unknown_key(file: &str) -> String {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let at = text.find('{').unwrap() + 1;
    format!("{}\"bogus_key\": 1,{}", &text[..at], &text[at..])
}

#[test]
fn monte_carlo_experiments_read_and_reject_an_unknown_key() {
    for file in [
        "experiments/montecarlo.json",
        "experiments/ci/montecarlo.json",
    ] {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        MonteCarloExperiment::parse(&text, file).unwrap();
        let e = MonteCarloExperiment::parse(&with_unknown_key(file), file)
            .unwrap_err()
            .to_string();
        assert!(e.contains(file) && e.contains("bogus_key"), "{e}");
    }
}

#[test]
fn identification_experiments_read_and_reject_an_unknown_key() {
    for file in ["experiments/identify.json", "experiments/ci/identify.json"] {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        IdentifyExperiment::parse(&text, file).unwrap();
        let e = IdentifyExperiment::parse(&with_unknown_key(file), file)
            .unwrap_err()
            .to_string();
        assert!(e.contains(file) && e.contains("bogus_key"), "{e}");
    }
}
