//! The solves: every model, posture and load, every pattern, for the nominal parameters
//! and for each perturbed set.

use std::sync::atomic::{AtomicUsize, Ordering};

use extensor_model::SolverOptions;
use extensor_model::network::{Model, Params, carry_positions};
use extensor_model::skeleton::Posture;
use extensor_montecarlo::perturb::{Sampler, params_of};
use extensor_montecarlo::{Geometry, MonteCarloExperiment};
use rayon::prelude::*;

use super::error::FeasibleError;
use super::experiment::FeasibleExperiment;
use super::result::{FeasibleResult, Group, PerturbedSet};
use crate::progress::Progress;

/// Nodes within this distance of a bone's axis (mm) move with it when a nominal solution is
/// carried over to a perturbed set's bones (every node of the finger).
const CARRY_REACH_MM: f64 = 60.0;

/// One of the experiment's models as loaded (parameters not yet applied) and how its
/// perturbed sets follow their bones.
#[derive(Clone)]
pub struct StudyModel {
    /// The model as its file gives it.
    pub model: Model,
    /// How a perturbed set's model is made on its bones.
    pub geometry: Geometry,
}

/// What [`feasible`] works on besides the experiment.
pub struct FeasibleInputs<'a> {
    /// One model per experiment model, in its order.
    pub models: &'a [StudyModel],
    /// Parameter overrides (entries a model does not have are left out for it).
    pub params: &'a Params,
    /// What names the parameters in errors (their file, or `-`).
    pub params_name: &'a str,
    /// One posture per experiment posture, with its name, in its order.
    pub postures: &'a [(String, Posture)],
    /// The Monte Carlo experiment whose seed and ranges draw the perturbed sets, and whose
    /// `sets` says how many (`None`: no perturbed sets).
    pub montecarlo: Option<&'a MonteCarloExperiment>,
    /// The solver's settings.
    pub options: SolverOptions,
}

/// `params` without the structures, strings and pulleys `model` does not have.
pub fn restrict(params: &Params, model: &Model) -> Params {
    let mut p = params.clone();
    p.structures.retain(|s, _| model.has_structure(s));
    p.strings.retain(|s, _| model.string_index(s).is_some());
    p.pulleys.retain(|s, _| model.skeleton.has_pulley(s));
    p
}

/// The feasible tendon and fingertip force sets of `exp`: every model x posture x load,
/// every pattern of its muscles by the rule (from its own drape:
/// `extensor_montecarlo::feasible`), for the nominal parameters and, with
/// `inputs.montecarlo`, for each of its perturbed sets. Progress counts model-posture
/// groups of the nominal parameters, then perturbed sets.
///
/// ```
/// use extensor_study::feasible::{FeasibleExperiment, FeasibleInputs, StudyModel, feasible};
/// use extensor_model::network::{Model, Params};
/// use extensor_model::skeleton::Posture;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/models/trivial.json");
/// let model = Model::load(path.as_ref())?;
/// let exp = FeasibleExperiment {
///     schema: "extensor-experiment/1".into(),
///     name: "one posture".into(),
///     description: String::new(),
///     models: vec!["trivial".into()],
///     postures: vec!["mid-flexion".into()],
///     loads_n: vec![2.9],
///     muscles: vec!["EDC".into(), "LU".into()],
///     medial: "medial_tendon".into(),
///     terminal: "terminal_tendon".into(),
///     montecarlo: "experiments/montecarlo.json".into(),
/// };
/// let models = [StudyModel { model, geometry: extensor_montecarlo::Geometry::Morphed }];
/// let postures = [("mid-flexion".to_string(), Posture::new(45.0, 45.0, 10.0))];
/// let inputs = FeasibleInputs {
///     models: &models,
///     params: &Params::none(),
///     params_name: "-",
///     postures: &postures,
///     montecarlo: None,
///     options: Default::default(),
/// };
/// let result = feasible(&exp, &inputs, &|_, _| {})?;
/// let r = &result.nominal[0].record;
/// assert!(r.tendon_area_n2 > 0.0 && r.failed_patterns.is_empty());
/// println!("tendon area {:.2} N², full loading {:?}", r.tendon_area_n2, r.full_loading);
/// # Ok(()) }
/// ```
pub fn feasible(
    exp: &FeasibleExperiment,
    inputs: &FeasibleInputs,
    progress: Progress,
) -> Result<FeasibleResult, FeasibleError> {
    let what = format!("experiment {:?}", exp.name);
    exp.check(&what)?;
    if inputs.models.len() != exp.models.len() || inputs.postures.len() != exp.postures.len() {
        return Err(FeasibleError::Inputs(format!(
            "{what}: {} models and {} postures given for its {} models and {} postures",
            inputs.models.len(),
            inputs.postures.len(),
            exp.models.len(),
            exp.postures.len()
        )));
    }
    let mut models = Vec::new();
    for (name, m) in exp.models.iter().zip(inputs.models) {
        exp.check_model(&what, name, &m.model)?;
        // Only the experiment's muscles pull: the rest of the network is left out
        // (Model::restricted_to: it carries nothing).
        let applied = restrict(inputs.params, &m.model)
            .apply(&m.model, inputs.params_name)
            .map_err(|e| FeasibleError::Inputs(e.to_string()))?
            .restricted_to(&exp.muscles);
        models.push(applied);
    }
    let sets = inputs.montecarlo.map_or(0, |mc| mc.sets);
    let total = models.len() * inputs.postures.len() + sets;
    let done = AtomicUsize::new(0);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    let nominal = solve_all(exp, &models, inputs, None, &tick)?;
    check_fingertips(&nominal, inputs.models)?;
    let per_run = exp.patterns() - 1;
    let mut solves = nominal.len() * per_run;
    let mut perturbed = Vec::new();
    if let Some(mc) = inputs.montecarlo {
        perturbed = perturbed_sets(exp, inputs, mc, &nominal, &models, &tick)?;
        solves += perturbed.len() * nominal.len() * per_run;
    }
    Ok(FeasibleResult {
        nominal,
        sets: perturbed,
        solves,
    })
}

/// A scene without a fingertip or joints reads no fingertip force: say so rather than
/// report a zero fingertip area.
fn check_fingertips(groups: &[Group], models: &[StudyModel]) -> Result<(), FeasibleError> {
    for g in groups {
        if let Some(p) = g
            .points
            .iter()
            .find(|p| !p.tip_sagittal_n.iter().all(|v| v.is_finite()))
        {
            let r = &g.record;
            return Err(FeasibleError::NoFingertip {
                model: r.model.clone(),
                source_file: models
                    .iter()
                    .find(|m| m.model.file.name == r.model)
                    .map_or_else(|| r.model.clone(), |m| m.model.source.clone()),
                posture: r.posture.clone(),
                load_n: r.load_n,
                pattern: p.pattern.to_string(),
            });
        }
    }
    Ok(())
}

/// The groups of each of `mc.sets` perturbed parameter sets, in parallel over the sets.
fn perturbed_sets(
    exp: &FeasibleExperiment,
    inputs: &FeasibleInputs,
    mc: &MonteCarloExperiment,
    nominal: &[Group],
    nominal_models: &[Model],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<PerturbedSet>, FeasibleError> {
    // The draws come from the first model's perturbables (the full model's: it has every
    // string the trivial one has), so that a set perturbs both models alike.
    let first = &inputs.models[0].model;
    let first = restrict(inputs.params, first)
        .apply(first, "base parameters")
        .map_err(|e| FeasibleError::Inputs(e.to_string()))?;
    let sampler = Sampler::new(mc, &first).map_err(|e| FeasibleError::Inputs(e.to_string()))?;
    let per_set: Vec<Result<PerturbedSet, FeasibleError>> = (0..mc.sets)
        .into_par_iter()
        .map(|k| {
            let draws = sampler.draws(k);
            let mut set_models = Vec::new();
            for m in inputs.models {
                let kept: Vec<_> = draws
                    .iter()
                    .filter(|d| d.quantity.applies_to(&m.model))
                    .cloned()
                    .collect();
                let p = params_of(&restrict(inputs.params, &m.model), &kept);
                let applied = m
                    .geometry
                    .apply(&p, &m.model, &format!("set {k}"))
                    .map_err(|e| FeasibleError::Solve {
                        context: format!("set {k}"),
                        message: e.to_string(),
                    })?;
                set_models.push(applied.restricted_to(&exp.muscles));
            }
            let groups = solve_all(
                exp,
                &set_models,
                inputs,
                Some((nominal, nominal_models)),
                &|| {},
            )
            .map_err(|e| FeasibleError::Solve {
                context: format!("set {k}"),
                message: e.to_string(),
            })?;
            tick();
            Ok(PerturbedSet { set_id: k, groups })
        })
        .collect();
    per_set.into_iter().collect()
}

/// Solves every model x posture x load of `exp` for `models` (one per experiment model,
/// parameters applied), in parallel over models and postures. `nominal`, when given, holds
/// the nominal groups and their models: each model-posture's first all-on pattern then
/// falls back, should its drape not solve, on the nominal one carried over to the group's
/// bones; a later load's on the first load's.
fn solve_all(
    exp: &FeasibleExperiment,
    models: &[Model],
    inputs: &FeasibleInputs,
    nominal: Option<(&[Group], &[Model])>,
    on_group: &(dyn Fn() + Sync),
) -> Result<Vec<Group>, FeasibleError> {
    let postures = inputs.postures;
    let pairs: Vec<(usize, usize)> = (0..models.len())
        .flat_map(|m| (0..postures.len()).map(move |p| (m, p)))
        .collect();
    let per_pair: Vec<Result<Vec<Group>, FeasibleError>> = pairs
        .par_iter()
        .map(|&(mi, pi)| {
            let (posture_name, posture) = &postures[pi];
            let mut out = Vec::new();
            let mut start = nominal.and_then(|(groups, nominal_models)| {
                let g = groups.iter().find(|g| {
                    g.record.model == exp.models[mi]
                        && &g.record.posture == posture_name
                        && Some(&g.record.load_n) == exp.loads_n.first()
                })?;
                Some(carry_positions(
                    g.all_on.as_ref()?,
                    &nominal_models[mi].skeleton,
                    &models[mi].skeleton,
                    *posture,
                    CARRY_REACH_MM,
                ))
            });
            for &load in &exp.loads_n {
                let context = || format!("{} {posture_name} {load} N", exp.models[mi]);
                let set = extensor_montecarlo::feasible::solve_patterns(
                    &models[mi],
                    *posture,
                    load,
                    &exp.muscles,
                    &exp.medial,
                    &exp.terminal,
                    &inputs.options,
                    start.as_deref(),
                )
                .map_err(|e| FeasibleError::Solve {
                    context: context(),
                    message: e.to_string(),
                })?;
                let mut g = Group::of(&exp.models[mi], posture_name, load, &set)?;
                if nominal.is_none() {
                    g.all_on = set.all_on.clone();
                }
                start = set.all_on;
                out.push(g);
            }
            on_group();
            Ok(out)
        })
        .collect();
    let mut groups = Vec::new();
    for g in per_pair {
        groups.extend(g?);
    }
    Ok(groups)
}
