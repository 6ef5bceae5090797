//! What the free-finger tests share: the shipped models and passive file, the study's loads,
//! and the ruptures.

use std::path::{Path, PathBuf};

use extensor_model::lesion::{self, Lesion};
use extensor_model::network::{Loads, Model};
use extensor_model::passive::PassiveModel;

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn model(name: &str) -> Model {
    Model::load(&repo().join(format!("data/models/{name}.json"))).expect("a shipped model")
}

/// The passive moments the `posture` command uses by default.
pub fn kamper() -> PassiveModel {
    PassiveModel::read(&repo().join("data/passive/kamper2002.json")).expect("the shipped file")
}

/// EDC alone at `n` N.
pub fn edc(n: f64) -> Loads {
    [("EDC".to_string(), n)].into_iter().collect()
}

/// The study's load set: EDC, UI, RI and LU at `n` N each.
pub fn study(n: f64) -> Loads {
    ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|m| (m.to_string(), n))
        .collect()
}

/// `model` with every string of `structures` ruptured at its middle, through the lesion
/// module (`rupture:S`), at the model's reference posture; what no longer holds is pruned.
pub fn without(model: &Model, structures: &[&str]) -> Model {
    let lesions: Vec<Lesion> = structures
        .iter()
        .map(|s| Lesion::parse(&format!("rupture:{s}")).expect("a rupture spec"))
        .collect();
    lesion::apply(model, &lesions, model.file.reference_posture)
        .expect("the lesions apply")
        .model
}
