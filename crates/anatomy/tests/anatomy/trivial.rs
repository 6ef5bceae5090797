//! The trivial model is the full model without the structures that join a lateral band to
//! the medial band (the study's "trivial": no hood, no intercrossing fibres), and nothing
//! else differs: the test lists what it lacks, by name, and checks that every other node,
//! string and muscle, and every setting, is the full model's, value for value and in order.

use std::collections::BTreeSet;

use extensor_anatomy::{full, trivial};

use crate::common::skeleton;

#[test]
fn the_trivial_model_lacks_the_hood_and_the_fibres_and_nothing_else() {
    let skeleton = skeleton();
    let full = full(&skeleton).expect("full");
    let trivial = trivial(&skeleton).expect("trivial");

    // What it lacks: the hood's transverse and oblique fibres on each side, and the five
    // fibres of each of the four bundles (both layers, both sides).
    let structures: BTreeSet<String> = [
        "extensor_hood",
        "ulnar_interosseous_medial_fibers",
        "radial_interosseous_medial_fibers",
        "ulnar_extensor_lateral_fibers",
        "radial_extensor_lateral_fibers",
    ]
    .map(String::from)
    .into();
    let mut strings = BTreeSet::new();
    for (side, s) in [("ulnar", "u"), ("radial", "r")] {
        strings.insert(format!("hood_transverse_{s}"));
        strings.insert(format!("hood_oblique_{s}"));
        for i in 1..=5 {
            strings.insert(format!("{side}_interosseous_medial_fiber_{i}"));
            strings.insert(format!("{side}_extensor_lateral_fiber_{i}"));
        }
    }
    // Every node of the hood and the fibres is a junction on a band, which stays.
    let nodes: BTreeSet<String> = BTreeSet::new();
    assert_eq!(strings.len(), 24);

    let removed: Vec<_> = full
        .strings
        .iter()
        .filter(|s| !trivial.strings.iter().any(|t| t.name == s.name))
        .collect();
    assert_eq!(
        removed
            .iter()
            .map(|s| s.name.clone())
            .collect::<BTreeSet<_>>(),
        strings
    );
    assert_eq!(
        removed
            .iter()
            .map(|s| s.structure.clone())
            .collect::<BTreeSet<_>>(),
        structures
    );
    let kept: Vec<_> = full
        .strings
        .iter()
        .filter(|s| !strings.contains(&s.name))
        .cloned()
        .collect();
    assert_eq!(trivial.strings, kept, "the other strings, in order");
    assert!(
        trivial
            .strings
            .iter()
            .all(|s| !structures.contains(&s.structure))
    );
    let kept_nodes: Vec<_> = full
        .nodes
        .iter()
        .filter(|n| !nodes.contains(&n.name))
        .cloned()
        .collect();
    assert_eq!(trivial.nodes, kept_nodes, "the nodes, in order");
    assert_eq!(trivial.muscles, full.muscles);
    assert_eq!(
        (
            &trivial.schema,
            &trivial.skeleton,
            trivial.kappa,
            trivial.element_length,
            trivial.reference_posture
        ),
        (
            &full.schema,
            &full.skeleton,
            full.kappa,
            full.element_length,
            full.reference_posture
        )
    );
    assert_eq!(
        (full.name.as_str(), trivial.name.as_str()),
        ("full", "trivial")
    );
    assert_ne!(trivial.description, full.description);
}
