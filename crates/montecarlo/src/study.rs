//! Solving the perturbed sets: every set in every posture under every load, in parallel.
//!
//! A set's model is the study's model with the set's parameters, its geometry following the
//! set's bones by the study's [`Geometry`] (rebuilt on them, or morphed). Either way every
//! set has the nominal model's nodes and elements (see [`extensor_model::network::Layout`]),
//! so one solver's sparse analysis serves every set.
//!
//! Each (set, posture, load) is one question with one answer, the rule of
//! [`extensor_model::equilibrium`]: the equilibrium reached from the set's own drape (a
//! cold solve). It does not depend on the other sets, their order or the threads. In
//! flexion the full model has more than one equilibrium and a warm start from the nominal
//! solution carried over to the set's bones (the rule before one equilibrium per question)
//! found another one than the set's drape in a tenth of the solves (the EDC on the other
//! side of the MCP head's crest). That carried solution is the fallback: a set whose drape
//! does not solve is solved from it before it counts as a failure (the case's `start` says
//! so), and a failure is recorded with its scene.
//!
//! # The force of a fibre
//!
//! A fibre's force is the tension of its string's middle element: the element whose
//! midpoint is nearest the string's middle by rest length (for an even count, the mean of the
//! two equally near). Along a fibre that touches nothing the tension is the same in every
//! element; the middle keeps clear of the junctions where a fibre meets its bands.

use std::collections::BTreeMap;

use extensor_model::network::{Loads, Model, Params, assemble, carry_positions, set_loads};
use extensor_model::scene::Scene;
use extensor_model::skeleton::Posture;
use extensor_model::{Equilibrium, SceneSolver, SolverOptions};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::MonteCarloError;
use crate::experiment::MonteCarloExperiment;
use crate::geometry::Geometry;
use crate::perturb::{Perturbable, Perturbed, draw, params_of, perturbables};

/// Nodes within this distance of a bone's axis (mm) move with the bone when a nominal
/// solution is carried over to a set's skeleton: every node of the finger (the far anchors of
/// the restraints stay).
const CARRY_REACH_MM: f64 = 60.0;

/// One fibre of a bundle: the elements whose mean tension is its force (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Fiber {
    /// The bundle (structure).
    pub bundle: String,
    /// The fibre number.
    pub number: u32,
    /// Its middle element(s), indices into the scene's elements.
    pub elements: Vec<usize>,
}

/// The force of one fibre in one set, posture and load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FiberForce {
    /// The set (0-based).
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load on each muscle (N).
    pub load_n: f64,
    /// The bundle (structure).
    pub structure: String,
    /// Fibre number.
    pub fiber: u32,
    /// Its force (N).
    pub force_n: f64,
}

/// A bundle's mean fibre force in one set, posture and load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BundleMean {
    /// The set.
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// The bundle.
    pub bundle: String,
    /// Mean over its fibres (N).
    pub mean_force_n: f64,
}

/// Solver figures of one solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseStats {
    /// The set (`None` for the nominal model).
    pub set_id: Option<usize>,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Final residual force (N).
    pub max_residual_n: f64,
    /// Whether the equilibrium is stable.
    pub stable: Option<bool>,
    /// Where the solve started: the set's drape (the rule) or, where that did not converge,
    /// the nominal solution carried over (see the module docs).
    pub start: extensor_model::Start,
    /// Free nodes whose position the equilibrium does not determine (slack chains; see
    /// [`extensor_model::readout::Readout::undetermined`]): no output reads them.
    pub undetermined_nodes: usize,
}

/// A solve that failed: what is needed to rerun it.
#[derive(Debug, Clone)]
pub struct CaseFailure {
    /// The set.
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Why.
    pub reason: String,
    /// The scene that failed (its positions the drape the rule starts from), to save and
    /// rerun.
    pub scene: Box<Scene>,
}

/// One set's results.
#[derive(Debug, Clone)]
pub struct SetResult {
    /// The set.
    pub set_id: usize,
    /// Its draws.
    pub perturbed: Vec<Perturbed>,
    /// Fibre forces (posture, load, bundle, fibre order).
    pub fibers: Vec<FiberForce>,
    /// Bundle means.
    pub bundles: Vec<BundleMean>,
    /// Solver figures of each solve.
    pub stats: Vec<CaseStats>,
    /// Solves that failed.
    pub failures: Vec<CaseFailure>,
}

/// A prepared study: the base model, the draws' definitions and the nominal solutions.
#[derive(Debug, Clone)]
pub struct Study {
    /// The model as loaded from its file.
    pub model: Model,
    /// The base parameter overrides (e.g. identified ones).
    pub base: Params,
    /// The model with them.
    pub base_model: Model,
    /// The experiment.
    pub experiment: MonteCarloExperiment,
    /// Postures by name, in the experiment's order.
    pub postures: Vec<(String, Posture)>,
    /// Solver settings.
    pub opts: SolverOptions,
    /// What is perturbed.
    pub perturbables: Vec<Perturbable>,
    /// The nominal equilibria, per posture then load.
    pub nominal: Vec<Vec<Equilibrium>>,
    /// The nominal scenes, per posture then load.
    pub nominal_scenes: Vec<Vec<Scene>>,
    /// How each set's model follows its bones.
    pub geometry: Geometry,
    fibers: Vec<Fiber>,
}

impl Study {
    /// Prepares the study and solves the nominal model cold in every posture and load.
    /// `model` is the model as its file gives it; `geometry` says how each set's model (and
    /// the base one, should `base` change bones) follows its bones.
    pub fn new(
        model: Model,
        base: Params,
        experiment: MonteCarloExperiment,
        postures: Vec<(String, Posture)>,
        opts: SolverOptions,
        geometry: Geometry,
    ) -> Result<Study, MonteCarloError> {
        // Only the experiment's muscles pull: the parts of the network none of them reach
        // (the unloaded flexors) carry nothing and are left out (Model::restricted_to).
        let base_model = geometry
            .apply(&base, &model, "base parameters")?
            .restricted_to(&experiment.muscles);
        for m in &experiment.muscles {
            if !base_model.file.muscles.iter().any(|x| &x.name == m) {
                return Err(MonteCarloError::Mismatch(format!(
                    "the model has no muscle {m:?}"
                )));
            }
        }
        let perturbables = perturbables(&experiment, &base_model)?;
        let mut nominal = Vec::new();
        let mut nominal_scenes = Vec::new();
        let mut fibers = Vec::new();
        for (pname, posture) in &postures {
            let mut eqs = Vec::new();
            let mut scenes = Vec::new();
            for &load in &experiment.loads_n {
                let scene = assemble(&base_model, *posture, &loads(&experiment, load))?;
                let eq = SceneSolver::new(&scene)
                    .solve(&scene, None, &opts)
                    .map_err(|e| {
                        MonteCarloError::Mismatch(format!(
                            "the nominal model does not solve at {pname}, {load} N: {e}"
                        ))
                    })?;
                if fibers.is_empty() {
                    fibers = find_fibers(&scene, &experiment.bundles)?;
                }
                eqs.push(eq);
                scenes.push(scene);
            }
            nominal.push(eqs);
            nominal_scenes.push(scenes);
        }
        Ok(Study {
            model,
            base,
            base_model,
            experiment,
            postures,
            opts,
            perturbables,
            nominal,
            nominal_scenes,
            geometry,
            fibers,
        })
    }

    /// The draws of set `set`.
    pub fn draws(&self, set: usize) -> Vec<Perturbed> {
        draw(&self.perturbables, self.experiment.seed, set)
    }

    /// The parameter overrides of set `set`, for the model file.
    pub fn set_params(&self, set: usize) -> Params {
        params_of(&self.base, &self.draws(set))
    }

    /// Fibre forces and bundle means of one equilibrium.
    fn read(
        &self,
        set_id: usize,
        posture: &str,
        load: f64,
        eq: &Equilibrium,
    ) -> (Vec<FiberForce>, Vec<BundleMean>) {
        let mut fibers = Vec::with_capacity(self.fibers.len());
        let mut sums: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
        for f in &self.fibers {
            let force = f
                .elements
                .iter()
                .map(|&e| eq.readout.tensions[e])
                .sum::<f64>()
                / f.elements.len() as f64;
            let s = sums.entry(f.bundle.as_str()).or_default();
            s.0 += force;
            s.1 += 1;
            fibers.push(FiberForce {
                set_id,
                posture: posture.to_string(),
                load_n: load,
                structure: f.bundle.clone(),
                fiber: f.number,
                force_n: force,
            });
        }
        let bundles = self
            .experiment
            .bundles
            .iter()
            .map(|b| {
                let (sum, n) = sums[b.as_str()];
                BundleMean {
                    set_id,
                    posture: posture.to_string(),
                    load_n: load,
                    bundle: b.clone(),
                    mean_force_n: sum / n as f64,
                }
            })
            .collect();
        (fibers, bundles)
    }

    /// Fibre forces and bundle means of the nominal model, with set id `usize::MAX`.
    pub fn nominal_forces(&self) -> (Vec<FiberForce>, Vec<BundleMean>) {
        let mut f = Vec::new();
        let mut b = Vec::new();
        for (pi, (pname, _)) in self.postures.iter().enumerate() {
            for (li, &load) in self.experiment.loads_n.iter().enumerate() {
                let (ff, bb) = self.read(usize::MAX, pname, load, &self.nominal[pi][li]);
                f.extend(ff);
                b.extend(bb);
            }
        }
        (f, b)
    }

    /// The model of set `set`: the study's model with the set's parameters, its geometry
    /// following the set's bones by the study's [`Geometry`], restricted to the experiment's
    /// muscles. A set whose draws give an impossible finger (or a model that cannot be
    /// rebuilt on them) is an error.
    pub fn set_model(&self, set: usize, draws: &[Perturbed]) -> Result<Model, MonteCarloError> {
        let params = params_of(&self.base, draws);
        Ok(self
            .geometry
            .apply(&params, &self.model, &format!("set {set}"))
            .map_err(|source| MonteCarloError::ImpossibleSet { set, source })?
            .restricted_to(&self.experiment.muscles))
    }

    /// Solves one set in every posture and load. A set whose draws give an impossible finger
    /// is an error; a solve that fails is recorded in the result.
    pub fn run_set(
        &self,
        set_id: usize,
        solver: &mut Option<SceneSolver>,
    ) -> Result<SetResult, MonteCarloError> {
        let perturbed = self.draws(set_id);
        let model = self.set_model(set_id, &perturbed)?;
        let mut out = SetResult {
            set_id,
            perturbed,
            fibers: Vec::new(),
            bundles: Vec::new(),
            stats: Vec::new(),
            failures: Vec::new(),
        };
        for (pi, (pname, posture)) in self.postures.iter().enumerate() {
            let mut scene = assemble(
                &model,
                *posture,
                &loads(&self.experiment, self.experiment.loads_n[0]),
            )
            .map_err(|source| MonteCarloError::ImpossibleSet {
                set: set_id,
                source,
            })?;
            for (li, &load) in self.experiment.loads_n.iter().enumerate() {
                set_loads(&mut scene, &loads(&self.experiment, load))?;
                // The fallback: the nominal solution, carried along with the perturbed bones.
                let carried = carry_positions(
                    &self.nominal[pi][li].positions,
                    &self.base_model.skeleton,
                    &model.skeleton,
                    *posture,
                    CARRY_REACH_MM,
                );
                let solver = solver.get_or_insert_with(|| SceneSolver::new(&scene));
                // The rule: from the set's drape; only if that fails, from the carried nominal
                // solution, before it counts as a failure.
                match solver.equilibrium(&scene, Some(&carried), &self.opts) {
                    Ok(eq) => {
                        out.stats.push(CaseStats {
                            set_id: Some(set_id),
                            posture: pname.clone(),
                            load_n: load,
                            iterations: eq.minimum.iterations,
                            max_residual_n: eq.minimum.max_residual,
                            stable: eq.minimum.stable,
                            start: eq.start,
                            undetermined_nodes: eq.readout.undetermined.len(),
                        });
                        let (f, b) = self.read(set_id, pname, load, &eq);
                        out.fibers.extend(f);
                        out.bundles.extend(b);
                    }
                    Err(e) => {
                        // The scene as the rule solves it: from its own drape.
                        let failed = scene.clone();
                        out.failures.push(CaseFailure {
                            set_id,
                            posture: pname.clone(),
                            load_n: load,
                            reason: e.to_string(),
                            scene: Box::new(failed),
                        });
                    }
                }
            }
        }
        Ok(out)
    }

    /// Solves the sets `set_ids` in parallel (rayon), in order of the ids given.
    /// `on_set` is called after each set (from any thread). An impossible set is an error:
    /// the first in the order of `set_ids`, whatever the number of threads (every set is
    /// solved before it is chosen).
    pub fn run(
        &self,
        set_ids: &[usize],
        on_set: &(dyn Fn() + Sync),
    ) -> Result<Vec<SetResult>, MonteCarloError> {
        let results: Vec<Result<SetResult, MonteCarloError>> = set_ids
            .par_iter()
            .map_init(
                || None::<SceneSolver>,
                |solver, &k| {
                    let r = self.run_set(k, solver);
                    on_set();
                    r
                },
            )
            .collect();
        results.into_iter().collect()
    }
}

/// The loads of `exp` at `load` N: its muscles at the load, the model's others at 0.
fn loads(exp: &MonteCarloExperiment, load: f64) -> Loads {
    exp.muscles.iter().map(|m| (m.clone(), load)).collect()
}

/// The fibres of each bundle, in bundle then fibre-number order, with their middle elements.
pub fn find_fibers(scene: &Scene, bundles: &[String]) -> Result<Vec<Fiber>, MonteCarloError> {
    let mut out = Vec::new();
    for b in bundles {
        // Elements of each string of the bundle, in scene order (which is path order).
        let mut strings: BTreeMap<u32, (String, Vec<usize>)> = BTreeMap::new();
        for (i, e) in scene.elements.iter().enumerate() {
            if &e.structure == b {
                let number = e.fiber.ok_or_else(|| {
                    MonteCarloError::Mismatch(format!(
                        "bundle {b:?}: element {i} has no fibre number"
                    ))
                })?;
                let entry = strings
                    .entry(number)
                    .or_insert_with(|| (e.string.clone().unwrap_or_default(), Vec::new()));
                if entry.0 != e.string.clone().unwrap_or_default() {
                    return Err(MonteCarloError::Mismatch(format!(
                        "bundle {b:?}: fibre {number} is two strings ({} and {:?})",
                        entry.0, e.string
                    )));
                }
                entry.1.push(i);
            }
        }
        if strings.is_empty() {
            return Err(MonteCarloError::Mismatch(format!(
                "the model has no fibre bundle {b:?}"
            )));
        }
        for (number, (_, elements)) in strings {
            let rest: Vec<f64> = elements
                .iter()
                .map(|&e| scene.elements[e].rest_length)
                .collect();
            let total: f64 = rest.iter().sum();
            let mut start = 0.0;
            let mut distance: Vec<(f64, usize)> = Vec::new();
            for (k, r) in rest.iter().enumerate() {
                distance.push(((start + r / 2.0 - total / 2.0).abs(), elements[k]));
                start += r;
            }
            let nearest = distance.iter().map(|d| d.0).fold(f64::INFINITY, f64::min);
            let middle: Vec<usize> = distance
                .iter()
                .filter(|d| d.0 <= nearest + 1e-9 * total)
                .map(|d| d.1)
                .collect();
            out.push(Fiber {
                bundle: b.clone(),
                number,
                elements: middle,
            });
        }
    }
    Ok(out)
}
