//! The deformity: the free posture of the intact and of the lesioned finger under the same
//! loads, from the same start ([`extensor_model::free_posture`]), joint by joint.

use extensor_model::free_posture::{FreeFingerLoads, FreePostureOptions, solve_free_posture};
use extensor_model::network::{Loads, Model};
use extensor_model::passive::PassiveModel;
use extensor_model::skeleton::{Joint, Posture};

use super::compare::LesionInputs;
use super::report::FreePostureRow;

/// The free postures of a lesion comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeComparison {
    /// Per load case and flexion joint: the intact and the lesioned rest.
    pub rows: Vec<FreePostureRow>,
    /// What was solved and how, for the report.
    pub note: String,
    /// Load cases whose free posture could not be found, side named, and why.
    pub failures: Vec<String>,
    /// Network equilibria solved (warm and cold).
    pub solves: usize,
}

/// The load cases: the study's first muscle alone (the extrinsic extensor, EDC, in the
/// study), and all its muscles together, each at the study's load.
fn cases(inputs: &LesionInputs) -> Vec<(String, Loads)> {
    let at = |ms: &[String]| -> Loads { ms.iter().map(|m| (m.clone(), inputs.load_n)).collect() };
    let mut out = Vec::new();
    if let Some(first) = inputs.muscles.first() {
        out.push((first.clone(), at(std::slice::from_ref(first))));
    }
    if inputs.muscles.len() > 1 {
        out.push((inputs.muscles.join("+"), at(inputs.muscles)));
    }
    out
}

/// Solves the free posture of the intact and the lesioned model from `start` under each
/// load case (the first study muscle alone, then all of them), with the joints'
/// passive moments `passive`. A muscle the lesions detached pulls nothing on the lesioned
/// side; an adhered model is solved whole (see [`FreePostureOptions::whole_network`]). A
/// case that does not solve on either side is listed in `failures`, not guessed.
pub fn free_postures(
    inputs: &LesionInputs,
    passive: &PassiveModel,
    start: Posture,
) -> FreeComparison {
    let base = FreePostureOptions {
        solver: inputs.options,
        ..FreePostureOptions::default()
    };
    let lesioned_opts = FreePostureOptions {
        whole_network: inputs.lesioned.record.has_adhesion(),
        ..base
    };
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    let mut solves = 0;
    for (label, loads) in cases(inputs) {
        let (kept, _) = inputs.lesioned.loads(&loads);
        let mut rest = |side: &str, model: &Model, loads: Loads, opts: &FreePostureOptions| {
            if loads.values().all(|f| *f == 0.0) {
                failures.push(format!(
                    "free posture, {side}, {label}: no muscle of the case pulls (the lesions detached them)"
                ));
                return None;
            }
            let free = FreeFingerLoads {
                muscles: loads,
                fingertip_force_n: None,
                offset_nmm: [0.0; 3],
            };
            match solve_free_posture(model, &free, passive, start, opts) {
                Ok(r) => {
                    solves += r.inner_solves;
                    Some(r.evaluation.posture)
                }
                Err(e) => {
                    failures.push(format!("free posture, {side}, {label}: {e}"));
                    None
                }
            }
        };
        let intact = rest("intact", inputs.intact, loads.clone(), &base);
        let lesioned = rest("lesioned", &inputs.lesioned.model, kept, &lesioned_opts);
        if let (Some(i), Some(l)) = (intact, lesioned) {
            for joint in Joint::FLEXION {
                let (a, b) = (joint.angle(&i), joint.angle(&l));
                rows.push(FreePostureRow {
                    muscles: label.clone(),
                    joint: joint.name().to_string(),
                    intact_deg: a,
                    lesioned_deg: b,
                    deformity_deg: b - a,
                });
            }
        }
    }
    let note = format!(
        "the joint angles at which the network's torques balance the joints' passive moments \
         ({}), from MCP {}, PIP {}, DIP {} deg, ab/adduction held; each rest's network solved \
         from its drape; residual below {:.0e} N·mm per joint",
        passive.name, start.mcp, start.pip, start.dip, base.tolerance_nmm
    );
    FreeComparison {
        rows,
        note,
        failures,
        solves,
    }
}
