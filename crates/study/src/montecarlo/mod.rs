//! The study's Monte Carlo: perturbed parameter sets about base parameters, each solved in
//! the experiment's postures and loads, every fibre's force read out (the experiment file is
//! [`MonteCarloExperiment`], `experiments/montecarlo.json`).
//!
//! [`study`] prepares a run (its nominal solves included) and [`run`] solves a list of sets,
//! reporting each finished set through a [`Progress`]; the runner writes the tables. A merge
//! of a sharded run prepares the same study again with [`study`].
//!
//! ```
//! use extensor_model::network::{Model, Params};
//! use extensor_model::skeleton::Posture;
//! use extensor_montecarlo::MonteCarloExperiment;
//! use extensor_study::montecarlo;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
//! let exp = MonteCarloExperiment::parse(
//!     &std::fs::read_to_string(root.join("experiments/ci/montecarlo.json"))?,
//!     "experiments/ci/montecarlo.json",
//! )?;
//! let model = Model::load(&root.join("data/models/full.json"))?;
//! let postures = vec![("extension".to_string(), Posture::parse_angles("0,0,0")?)];
//! // Two sets in one posture at one load.
//! let exp = MonteCarloExperiment { sets: 2, postures: vec!["extension".into()], loads_n: vec![2.9], ..exp };
//! let study = montecarlo::study(model, Params::none(), exp, postures, "data/models/full.json")?;
//! let sets = montecarlo::run(&study, &[0, 1], &|_, _| {})?;
//! assert_eq!(sets.len(), 2);
//! assert!(sets.iter().all(|s| s.failures.is_empty() && !s.bundles.is_empty()));
//! # Ok(()) }
//! ```

pub mod summary;

use std::sync::atomic::{AtomicUsize, Ordering};

use extensor_model::SolverOptions;
use extensor_model::network::{Model, ModelFile, Params};
use extensor_model::skeleton::Posture;
use extensor_montecarlo::{Geometry, MonteCarloError, MonteCarloExperiment, SetResult, Study};

use crate::progress::Progress;

/// How the perturbed sets of `model` (as loaded from its file) follow their bones, and
/// why: rebuilt by the anatomy crate when the file is exactly what it builds, under the
/// file's `name`, on the file's own skeleton (a built-in model: data/models/full.json,
/// trivial.json, demo.json, or an unchanged copy, whatever path it gives its skeleton);
/// otherwise morphed (a user's own model, or a built-in one edited by hand, which a rebuild
/// would silently undo). `source` is how the words name the model's file.
pub fn geometry_of(model: &Model, source: &str) -> (Geometry, String) {
    use extensor_anatomy::compare::{Json, first_difference};
    use extensor_anatomy::models::{NAMES, build, file_text};
    let name = model.file.name.clone();
    let morphed = |why: String| {
        (
            Geometry::Morphed,
            format!(
                "morphed: {why}, so each set's nodes keep their fraction along their bone and \
                 their distance from its surface, and its rest lengths stay those of the \
                 model's own skeleton"
            ),
        )
    };
    let built = match build(&name, &model.skeleton) {
        None => {
            return morphed(format!(
                "{} is not a model the anatomy crate builds (its name {name:?} is none of {})",
                source,
                NAMES.join(", ")
            ));
        }
        Some(Err(e)) => {
            return morphed(format!(
                "the anatomy crate's {name:?} does not build on the skeleton of {}: {e}",
                source
            ));
        }
        // The skeleton file's path is not geometry (the model's skeleton is what it was
        // built on): a copy of a built-in model elsewhere names it otherwise.
        Some(Ok(built)) => ModelFile {
            skeleton: model.file.skeleton.clone(),
            ..built
        },
    };
    if built != model.file {
        let difference = match (
            Json::parse(&file_text(&model.file)),
            Json::parse(&file_text(&built)),
        ) {
            (Ok(a), Ok(b)) => first_difference(&a, &b).map_or(String::new(), |d| format!(" ({d})")),
            _ => String::new(),
        };
        return morphed(format!(
            "{} is not what the anatomy crate's {name:?} builds on its skeleton{difference}",
            source
        ));
    }
    let rebuild: extensor_montecarlo::Rebuilder = std::sync::Arc::new(move |skeleton| {
        build(&name, skeleton)
            .expect("a name the anatomy crate builds")
            .map_err(|e| e.to_string())
    });
    (
        Geometry::Rebuilt(rebuild),
        format!(
            "rebuilt: {} is the anatomy crate's {:?}, built again on each set's skeleton, \
             its nodes at their landmarks and its pre-strain rest lengths measured there, with \
             the nominal model's element counts; parameter rest lengths are carried as their \
             change from the model's own",
            source, model.file.name
        ),
    )
}

/// The study of `exp` on `model` about `base` (nominal solves included), in `postures` (the
/// experiment's names, resolved), its sets following their bones as [`geometry_of`] chooses;
/// `source` names the model's file in the geometry rule's words.
pub fn study(
    model: Model,
    base: Params,
    exp: MonteCarloExperiment,
    postures: Vec<(String, Posture)>,
    source: &str,
) -> Result<Study, MonteCarloError> {
    let (geometry, _) = geometry_of(&model, source);
    Study::new(
        model,
        base,
        exp,
        postures,
        SolverOptions::default(),
        geometry,
    )
}

/// What `study`'s geometry rule is and why it was chosen, in words (`source` as in
/// [`geometry_of`]).
pub fn geometry_rule(study: &Study, source: &str) -> String {
    let (rule, why) = geometry_of(&study.model, source);
    if rule.name() == study.geometry.name() {
        why
    } else {
        format!("{}: chosen by the caller", study.geometry.name())
    }
}

/// Solves the sets `ids` of `study` in parallel, the results in the order of `ids`;
/// `progress` hears of each set as it finishes.
pub fn run(
    study: &Study,
    ids: &[usize],
    progress: Progress,
) -> Result<Vec<SetResult>, MonteCarloError> {
    let done = AtomicUsize::new(0);
    let total = ids.len();
    study.run(ids, &|| {
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    })
}
