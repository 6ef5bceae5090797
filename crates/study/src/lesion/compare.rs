//! The solves of a lesion comparison: every study posture, the study's muscle patterns,
//! the intact model and the lesioned one.

use std::collections::BTreeMap;

use extensor_model::SolverOptions;
use extensor_model::lesion::Lesioned;
use extensor_model::moment_arm::moment_arms;
use extensor_model::network::Model;
use extensor_model::skeleton::{Joint, Posture};
use extensor_montecarlo::feasible::{Network, solve_patterns_on};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::feasible::{FeasibleError, Group, PatternPoint};
use crate::progress::Progress;

/// Central-difference step of the moment arms by excursion (deg).
pub const MOMENT_ARM_STEP_DEG: f64 = 0.5;

/// What can go wrong in a lesion comparison.
#[derive(Debug, Error)]
pub enum LesionError {
    /// A model or its solve failed (the message names which side, posture and muscle).
    #[error("{0}")]
    Solve(String),
    /// The inputs do not fit together.
    #[error("{0}")]
    Inputs(String),
}

impl From<FeasibleError> for LesionError {
    fn from(e: FeasibleError) -> LesionError {
        LesionError::Inputs(e.to_string())
    }
}

/// What a comparison works on.
pub struct LesionInputs<'a> {
    /// The intact model (parameters applied).
    pub intact: &'a Model,
    /// The same model with the lesions applied (`extensor_model::lesion::apply`).
    pub lesioned: &'a Lesioned,
    /// The postures, with their names, in order.
    pub postures: &'a [(String, Posture)],
    /// The study's muscles, each at 0 or `load_n` in the feasible sets' patterns.
    pub muscles: &'a [String],
    /// The study's load (N).
    pub load_n: f64,
    /// The structure whose attachment force is the medial tendon's (on P2).
    pub medial: &'a str,
    /// The structure whose attachment force is the terminal tendon's (on P3).
    pub terminal: &'a str,
    /// The solver's settings.
    pub options: SolverOptions,
}

/// Intact or lesioned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The model as given.
    Intact,
    /// With the lesions.
    Lesioned,
}

/// The read-outs of one equilibrium that the comparison tabulates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Readings {
    /// Force of the medial tendon on P2 (N).
    pub medial_n: f64,
    /// Force of the terminal tendon on P3 (N).
    pub terminal_n: f64,
    /// Joint torques (N·mm, positive flexes), by joint.
    pub torques_nmm: BTreeMap<String, f64>,
    /// The sagittal fingertip force (N; distal, dorsal).
    pub tip_sagittal_n: [f64; 2],
    /// Newton iterations.
    pub iterations: usize,
    /// Largest free-node residual (N).
    pub max_residual_n: f64,
}

impl From<&PatternPoint> for Readings {
    fn from(p: &PatternPoint) -> Readings {
        Readings {
            medial_n: p.medial_n,
            terminal_n: p.terminal_n,
            torques_nmm: p.torques_nmm.clone(),
            tip_sagittal_n: p.tip_sagittal_n,
            iterations: p.iterations,
            max_residual_n: p.max_residual_n,
        }
    }
}

/// One posture and muscle pattern (each study muscle alone, then all together), intact and
/// lesioned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatternRow {
    /// Posture name.
    pub posture: String,
    /// `EDC`, ... for a muscle alone; `all` for every study muscle.
    pub pattern: String,
    /// The muscles pulling, at the load.
    pub muscles: Vec<String>,
    /// The intact model's; `None` when it did not solve.
    pub intact: Option<Readings>,
    /// The lesioned model's, with the detached muscles left out; `None` when it did not
    /// solve.
    pub lesioned: Option<Readings>,
}

/// One muscle's moment arm about one joint in one posture, intact and lesioned (mm,
/// positive flexes): torque over force at equilibrium, and minus the derivative of the
/// muscle-tendon path length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmRow {
    /// Posture name.
    pub posture: String,
    /// Muscle.
    pub muscle: String,
    /// Joint (`mcp_flexion`, `pip_flexion`, `dip_flexion`).
    pub joint: String,
    /// Intact, by torque (mm).
    pub intact_mm: Option<f64>,
    /// Lesioned, by torque (mm); `None` for a detached muscle or a failed solve.
    pub lesioned_mm: Option<f64>,
    /// Intact, by excursion (mm).
    pub intact_excursion_mm: Option<f64>,
    /// Lesioned, by excursion (mm).
    pub lesioned_excursion_mm: Option<f64>,
}

/// The solved comparison: the pattern table, the moment arms and the feasible sets'
/// groups of both models.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Each study muscle alone and all together, per posture.
    pub patterns: Vec<PatternRow>,
    /// Moment arms per posture, muscle and flexion joint.
    pub moment_arms: Vec<ArmRow>,
    /// The feasible sets of the intact model, one group per posture (named `intact`).
    pub intact: Vec<Group>,
    /// The feasible sets of the lesioned model, one group per posture (named `lesioned`;
    /// the patterns of the muscles it still has).
    pub lesioned: Vec<Group>,
    /// The muscles the lesions detached (left out of the lesioned side).
    pub detached: Vec<String>,
    /// Solves that failed, side, posture and muscle named.
    pub failures: Vec<String>,
    /// Equilibria solved.
    pub solves: usize,
}

/// Solves the intact and the lesioned model in every posture: every pattern of the
/// muscles at 0 or the load (the feasible sets, by the rule: each from its own drape), and
/// each muscle's moment arms about the MCP, PIP and DIP. A detached muscle pulls nothing
/// into the lesioned finger, so it is left out of the lesioned side's patterns (a pattern
/// maps to the one of the muscles that remain). With an adhesion the lesioned model is
/// solved whole, not on the network the pattern's muscles reach (a band stuck to one bone
/// and inserted on another is stretched by the posture with no muscle pulling it). Progress counts (side, posture) groups,
/// then moment-arm solves.
pub fn compare(inputs: &LesionInputs, progress: Progress) -> Result<Comparison, LesionError> {
    let detached = inputs.lesioned.record.detached_muscles.clone();
    let kept: Vec<String> = inputs
        .muscles
        .iter()
        .filter(|m| !detached.contains(m))
        .cloned()
        .collect();
    for m in inputs.muscles {
        if !inputs.intact.file.muscles.iter().any(|x| &x.name == m) {
            return Err(LesionError::Inputs(format!(
                "the model has no muscle {m:?}"
            )));
        }
    }
    let arms_tasks = inputs.postures.len() * (inputs.muscles.len() + kept.len());
    let total = 2 * inputs.postures.len() + arms_tasks;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        progress(
            done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
            total,
        )
    };
    // An adhesion fixes a band to a bone: a part of the network that no muscle of a
    // pattern pulls can then be stretched between two bones by the posture alone, and
    // carries force; `Model::restricted_to` would leave it out, so the lesioned model is
    // solved whole (every other muscle at 0 N).
    let adhered = inputs
        .lesioned
        .record
        .effects
        .iter()
        .any(|e| matches!(e, extensor_model::lesion::Effect::Pinned { .. }));
    let network = |side: Side| match side {
        Side::Lesioned if adhered => Network::Whole,
        _ => Network::Reached,
    };
    let sides = [
        (Side::Intact, inputs.intact, inputs.muscles.to_vec()),
        (Side::Lesioned, &inputs.lesioned.model, kept.clone()),
    ];
    let tasks: Vec<(usize, usize)> = (0..2)
        .flat_map(|s| (0..inputs.postures.len()).map(move |p| (s, p)))
        .collect();
    let groups: Vec<Result<Group, LesionError>> = tasks
        .par_iter()
        .map(|&(s, p)| {
            let (side, model, muscles) = &sides[s];
            let (name, posture) = &inputs.postures[p];
            let label = side_name(*side);
            let set = if muscles.is_empty() {
                None
            } else {
                Some(
                    solve_patterns_on(
                        model,
                        *posture,
                        inputs.load_n,
                        muscles,
                        inputs.medial,
                        inputs.terminal,
                        &inputs.options,
                        None,
                        network(*side),
                    )
                    .map_err(|e| LesionError::Solve(format!("{label}, {name}: {e}")))?,
                )
            };
            tick();
            match set {
                Some(set) => Ok(Group::of(label, name, inputs.load_n, &set)?),
                None => Err(LesionError::Solve(format!(
                    "{label}: every muscle is detached: nothing to solve"
                ))),
            }
        })
        .collect();
    let mut intact = Vec::new();
    let mut lesioned = Vec::new();
    for (k, g) in groups.into_iter().enumerate() {
        if tasks[k].0 == 0 {
            intact.push(g?);
        } else {
            lesioned.push(g?);
        }
    }
    let mut failures = Vec::new();
    let mut solves = 0;
    for g in intact.iter().chain(&lesioned) {
        solves += g.points.iter().filter(|p| p.iterations > 0).count();
        for f in &g.record.failed_patterns {
            failures.push(format!(
                "{}, {}, pattern {}: {}",
                g.record.model, g.record.posture, f.pattern, f.reason
            ));
        }
    }
    let patterns = pattern_rows(inputs, &kept, &intact, &lesioned);
    // Moment arms.
    let arm_tasks: Vec<(Side, usize, String)> = (0..inputs.postures.len())
        .flat_map(|p| {
            inputs
                .muscles
                .iter()
                .map(move |m| (Side::Intact, p, m.clone()))
                .chain(kept.iter().map(move |m| (Side::Lesioned, p, m.clone())))
        })
        .collect();
    let arms: Vec<Result<Vec<extensor_model::moment_arm::MomentArm>, String>> = arm_tasks
        .par_iter()
        .map(|(side, p, m)| {
            let model = match side {
                Side::Intact => inputs.intact,
                Side::Lesioned => &inputs.lesioned.model,
            };
            let (name, posture) = &inputs.postures[*p];
            let net = match network(*side) {
                Network::Whole => model.clone(),
                Network::Reached => model.restricted_to(std::slice::from_ref(m)),
            };
            let r = moment_arms(
                &net,
                *posture,
                m,
                inputs.load_n,
                &Joint::FLEXION,
                MOMENT_ARM_STEP_DEG,
                &inputs.options,
            )
            .map_err(|e| format!("{}, {name}, {m} alone (moment arms): {e}", side_name(*side)));
            tick();
            r
        })
        .collect();
    let mut by_key: BTreeMap<(Side, usize, String, String), (f64, f64)> = BTreeMap::new();
    for ((side, p, m), r) in arm_tasks.iter().zip(arms) {
        match r {
            Ok(rows) => {
                solves += rows.len() * 3;
                for a in rows {
                    by_key.insert(
                        (*side, *p, m.clone(), a.joint.to_string()),
                        (a.by_torque_mm, a.by_excursion_mm),
                    );
                }
            }
            Err(e) => failures.push(e),
        }
    }
    let mut moment_arms = Vec::new();
    for (p, (name, _)) in inputs.postures.iter().enumerate() {
        for m in inputs.muscles {
            for j in Joint::FLEXION {
                let get = |s: Side| by_key.get(&(s, p, m.clone(), j.to_string())).copied();
                let (i, l) = (get(Side::Intact), get(Side::Lesioned));
                moment_arms.push(ArmRow {
                    posture: name.clone(),
                    muscle: m.clone(),
                    joint: j.to_string(),
                    intact_mm: i.map(|v| v.0),
                    lesioned_mm: l.map(|v| v.0),
                    intact_excursion_mm: i.map(|v| v.1),
                    lesioned_excursion_mm: l.map(|v| v.1),
                });
            }
        }
    }
    Ok(Comparison {
        patterns,
        moment_arms,
        intact,
        lesioned,
        detached,
        failures,
        solves,
    })
}

/// `intact` or `lesioned`.
pub fn side_name(side: Side) -> &'static str {
    match side {
        Side::Intact => "intact",
        Side::Lesioned => "lesioned",
    }
}

/// Each muscle alone, then all: the intact point of the pattern and the lesioned point of
/// the same muscles less the detached ones.
fn pattern_rows(
    inputs: &LesionInputs,
    kept: &[String],
    intact: &[Group],
    lesioned: &[Group],
) -> Vec<PatternRow> {
    let bits = |on: &[String], of: &[String]| -> String {
        of.iter()
            .map(|m| if on.contains(m) { '1' } else { '0' })
            .collect()
    };
    let find = |g: &Group, pattern: &str| {
        g.points
            .iter()
            .find(|p| p.pattern.to_string() == pattern)
            .map(Readings::from)
    };
    let mut rows = Vec::new();
    for (p, (name, _)) in inputs.postures.iter().enumerate() {
        let mut cases: Vec<(String, Vec<String>)> = inputs
            .muscles
            .iter()
            .map(|m| (m.clone(), vec![m.clone()]))
            .collect();
        cases.push(("all".into(), inputs.muscles.to_vec()));
        for (pattern, on) in cases {
            let left: Vec<String> = on.iter().filter(|m| kept.contains(m)).cloned().collect();
            rows.push(PatternRow {
                posture: name.clone(),
                pattern,
                muscles: on.clone(),
                intact: find(&intact[p], &bits(&on, inputs.muscles)),
                lesioned: if left.is_empty() {
                    None
                } else {
                    find(&lesioned[p], &bits(&left, kept))
                },
            });
        }
    }
    rows
}
