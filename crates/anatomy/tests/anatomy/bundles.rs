//! Every fibre bundle of the full model carries a share of the load in the study's
//! experiment: the four bundles of the study's ANOVA (ulnar and radial interosseous medial
//! fibres, ulnar and radial extensor lateral fibres, experiments/montecarlo.json's
//! `bundles`) each carry at least 5 % of the load on one muscle in at least one of the
//! study's postures, at each of the study's loads (EDC, UI, RI and LU all at 2.9 N, then all
//! at 5.9 N: the experiment's `muscles`, `loads_n` and `postures`, data/postures.json).
//!
//! A bundle's force is the sum of its fibres' forces, each fibre's the tension of its middle
//! element, as the Monte Carlo reads it (`extensor_montecarlo::find_fibers`: the element
//! nearest the fibre's middle by rest length, clear of the junctions). The 5 % is a
//! requirement of the anatomy's revision: a bundle that carried less in every
//! posture would leave the study's ANOVA comparing bundles that transmit nothing (before the
//! anatomy revision, 0.01 mm² fibres carried at most 0.51 N together).

use extensor_model::network::{Loads, assemble};
use extensor_model::skeleton::PostureFile;
use extensor_model::{SolverOptions, solve};
use extensor_montecarlo::MonteCarloExperiment;
use extensor_montecarlo::study::find_fibers;

use crate::common::repo;
use crate::evidence::shipped;

/// The least share of one muscle's load a bundle carries in its best posture.
const SHARE: f64 = 0.05;

#[test]
fn every_fibre_bundle_carries_five_percent_of_the_load_in_some_study_posture() {
    let path = repo("experiments/montecarlo.json");
    let exp = MonteCarloExperiment::parse(&std::fs::read_to_string(&path).unwrap(), "montecarlo")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(exp.bundles.len(), 4, "the study's four bundles");
    let postures = PostureFile::read(&repo("data/postures.json")).unwrap();
    let model = shipped("full");
    let mut failures = Vec::new();
    for &load in &exp.loads_n {
        let loads: Loads = exp.muscles.iter().map(|m| (m.clone(), load)).collect();
        // Per bundle: (its largest force over the postures, in which posture).
        let mut best = vec![(0.0_f64, String::new()); exp.bundles.len()];
        for name in &exp.postures {
            let posture = postures.resolve(name).unwrap();
            let scene = assemble(&model, posture, &loads).unwrap();
            let eq = solve(&scene, &SolverOptions::default())
                .unwrap_or_else(|e| panic!("{name} at {load} N: {e}"));
            let fibres = find_fibers(&scene, &exp.bundles).unwrap();
            for (b, bundle) in exp.bundles.iter().enumerate() {
                let of: Vec<_> = fibres.iter().filter(|f| &f.bundle == bundle).collect();
                assert_eq!(of.len(), 5, "{bundle}: five fibres");
                let force: f64 = of
                    .iter()
                    .map(|f| {
                        let t: f64 = f.elements.iter().map(|&e| eq.readout.tensions[e]).sum();
                        t / f.elements.len() as f64
                    })
                    .sum();
                if force > best[b].0 {
                    best[b] = (force, name.clone());
                }
            }
        }
        for (bundle, (force, posture)) in exp.bundles.iter().zip(&best) {
            if *force < SHARE * load {
                failures.push(format!(
                    "{bundle} at {load} N: at most {force:.3} N (in {posture:?}), below {:.3} N",
                    SHARE * load
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
