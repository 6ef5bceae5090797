//! What the free-finger tests share: the shipped models and passive file, the study's loads,
//! and the hand-made lesions.

use std::path::{Path, PathBuf};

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

/// `model` with every string of the given structures removed, and the nodes and muscles no
/// string uses any more: a rupture of the whole structure, made by hand. The lesion module
/// (`lesion::apply`) replaces this helper once it is merged; the other strings keep their
/// layout (element counts and rest lengths), so they are the intact model's.
pub fn without(model: &Model, structures: &[&str]) -> Model {
    let mut out = model.clone();
    let keep: Vec<bool> = out
        .file
        .strings
        .iter()
        .map(|s| !structures.contains(&s.structure.as_str()))
        .collect();
    assert!(keep.iter().any(|k| !k), "no string of {structures:?}");
    let mut k = 0;
    out.file.strings.retain(|_| {
        k += 1;
        keep[k - 1]
    });
    let mut k = 0;
    out.layout.strings.retain(|_| {
        k += 1;
        keep[k - 1]
    });
    let used: std::collections::HashSet<String> = out
        .file
        .strings
        .iter()
        .flat_map(|s| s.path.iter().cloned())
        .collect();
    out.file.nodes.retain(|n| used.contains(&n.name));
    out.file.muscles.retain(|m| used.contains(&m.node));
    out.validate().expect("the lesioned model is valid");
    out
}
