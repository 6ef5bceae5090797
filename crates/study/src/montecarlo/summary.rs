//! The Monte Carlo's result files: summary.json (what the run was and what it gave, nothing
//! that changes from run to run) and run.json (what does: the command, wall time, threads),
//! and the summary computed from a study and its solved sets.

use extensor_model::Start;
use extensor_model::network::Params;
use extensor_montecarlo::{MonteCarloExperiment, SetResult, Study};
use serde::{Deserialize, Serialize};

use crate::files::{InputFile, Provenance, ResultFile};
use crate::robustness::FailureRecord;
use crate::shard::Shard;

/// DIR/montecarlo/run.json: what changes from run to run (the command, its wall time and
/// threads; for a merge, the shard folders it joined).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    /// `extensor-montecarlo-run/1`.
    pub schema: String,
    /// How it was made.
    pub provenance: Provenance,
    /// Wall time (s); `None` for a merge.
    pub wall_s: Option<f64>,
    /// Threads the sets were solved on; `None` for a merge.
    pub threads: Option<usize>,
    /// The shard folders a merge joined; `None` for a run.
    pub merged_from: Option<Vec<String>>,
}

impl ResultFile for RunFile {
    const SCHEMA: &'static str = "extensor-montecarlo-run/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// How a fibre's force is read, as the summary records it.
pub const FIBER_FORCE_DEFINITION: &str = "tension of the fibre string's middle element (the one whose midpoint is nearest the string's middle by rest length; the mean of two for an even count)";

/// Which equilibrium each solve is, as the summary records it.
pub const EQUILIBRIUM_RULE: &str = "each (set, posture, load) is the equilibrium reached from the set's own drape (a cold solve, whatever the other sets; extensor_model::equilibrium); only where that did not converge, from the nominal model's solution of the same posture and load carried over to the set's bones (counted in from_fallback)";

/// DIR/montecarlo/summary.json: what the run was (experiment, seed, inputs, revision, the
/// geometry rule) and what it gave (nominal forces, solver figures, failures); nothing that
/// changes from run to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// `extensor-montecarlo/1`.
    pub schema: String,
    /// The experiment, with the command line's overrides.
    pub experiment: MonteCarloExperiment,
    /// Its seed.
    pub seed: u64,
    /// Its number of sets.
    pub sets: usize,
    /// The shard this folder holds (1/1 for a whole run).
    pub shard: Shard,
    /// The sets it holds, ascending.
    pub set_ids: Vec<usize>,
    /// The input files and their hashes.
    pub inputs: Vec<InputFile>,
    /// The base parameters the sets were drawn about.
    pub base_params: Params,
    /// How the sets follow their bones: `rebuilt` or `morphed`.
    pub geometry: String,
    /// That rule and why it was chosen, in words.
    pub geometry_rule: String,
    /// The code revision.
    pub revision: String,
    /// How a fibre's force is read.
    pub fiber_force_definition: String,
    /// The nominal model's bundle means.
    pub nominal_bundle_means: Vec<NominalBundleMean>,
    /// The nominal solves' figures, posture by posture, load by load.
    pub nominal_solver: Vec<NominalSolve>,
    /// The sets' solver figures.
    pub solver: SolverSummary,
    /// The solves that failed.
    pub failures: Vec<FailureRecord>,
}

impl ResultFile for Summary {
    const SCHEMA: &'static str = "extensor-montecarlo/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

impl Summary {
    /// The summary of `results`, the sets of `study` this folder holds (shard `shard`),
    /// read from `inputs`, with `failures` the failed solves as recorded (their scenes
    /// written by the caller), made by code revision `revision`; `source` names the model's
    /// file as results show it.
    pub fn of(
        study: &Study,
        results: &[SetResult],
        inputs: &[InputFile],
        shard: Shard,
        failures: Vec<FailureRecord>,
        revision: String,
        source: &str,
    ) -> Summary {
        let solves: Vec<_> = results.iter().flat_map(|r| r.stats.iter()).collect();
        let iterations: Vec<usize> = solves.iter().map(|s| s.iterations).collect();
        let (_, nominal_bundles) = study.nominal_forces();
        Summary {
            schema: Summary::SCHEMA.into(),
            experiment: study.experiment.clone(),
            seed: study.experiment.seed,
            sets: study.experiment.sets,
            shard,
            set_ids: results.iter().map(|r| r.set_id).collect(),
            inputs: inputs.to_vec(),
            base_params: study.base.clone(),
            geometry: study.geometry.name().to_string(),
            geometry_rule: super::geometry_rule(study, source),
            revision,
            fiber_force_definition: FIBER_FORCE_DEFINITION.into(),
            nominal_bundle_means: nominal_bundles
                .iter()
                .map(|b| NominalBundleMean {
                    posture: b.posture.clone(),
                    load_n: b.load_n,
                    bundle: b.bundle.clone(),
                    mean_force_n: b.mean_force_n,
                })
                .collect(),
            nominal_solver: study
                .nominal
                .iter()
                .flatten()
                .map(|e| NominalSolve {
                    iterations: e.minimum.iterations,
                    max_residual_n: e.minimum.max_residual,
                })
                .collect(),
            solver: SolverSummary {
                method: "newton".into(),
                tolerance_n: study.opts.tolerance,
                equilibrium_rule: EQUILIBRIUM_RULE.into(),
                from_fallback: solves.iter().filter(|s| s.start != Start::Drape).count(),
                most_undetermined_nodes: solves
                    .iter()
                    .map(|s| s.undetermined_nodes)
                    .max()
                    .unwrap_or(0),
                solves: solves.len(),
                failures: failures.len(),
                mean_iterations: iterations.iter().sum::<usize>() as f64
                    / iterations.len().max(1) as f64,
                max_iterations: iterations.iter().copied().max().unwrap_or(0),
                worst_residual_n: solves.iter().map(|s| s.max_residual_n).fold(0.0, f64::max),
                unstable: solves.iter().filter(|s| s.stable == Some(false)).count(),
            },
            failures,
        }
    }

    /// The first key in which `other`, another part of a sharded run, differs from this one
    /// where every part of one run must agree (experiment, seed, sets, base parameters,
    /// geometry, inputs, revision); `None` when they agree.
    pub fn differs_from(&self, other: &Summary) -> Option<&'static str> {
        [
            ("experiment", self.experiment != other.experiment),
            ("seed", self.seed != other.seed),
            ("sets", self.sets != other.sets),
            ("base_params", self.base_params != other.base_params),
            ("geometry", self.geometry != other.geometry),
            ("inputs", self.inputs != other.inputs),
            ("revision", self.revision != other.revision),
        ]
        .into_iter()
        .find(|(_, differs)| *differs)
        .map(|(key, _)| key)
    }
}

/// A bundle's mean force in the nominal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalBundleMean {
    /// Posture name.
    pub posture: String,
    /// Load on each muscle (N).
    pub load_n: f64,
    /// The bundle.
    pub bundle: String,
    /// Mean over its fibres (N).
    pub mean_force_n: f64,
}

/// A nominal solve's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalSolve {
    /// Newton iterations.
    pub iterations: usize,
    /// Largest residual force at the end (N).
    pub max_residual_n: f64,
}

/// The sets' solver figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSummary {
    /// `newton`.
    pub method: String,
    /// The residual tolerance (N).
    pub tolerance_n: f64,
    /// Which equilibrium each solve is.
    pub equilibrium_rule: String,
    /// Solves that started from the nominal solution (their drape did not converge).
    pub from_fallback: usize,
    /// The most nodes of one solve the forces did not determine.
    pub most_undetermined_nodes: usize,
    /// Solves that converged.
    pub solves: usize,
    /// Solves that failed.
    pub failures: usize,
    /// Mean Newton iterations per solve.
    pub mean_iterations: f64,
    /// Most Newton iterations of one solve.
    pub max_iterations: usize,
    /// Largest residual of any solve (N).
    pub worst_residual_n: f64,
    /// Equilibria found unstable.
    pub unstable: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_round_trips() {
        let exp_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../experiments/ci/montecarlo.json");
        let text = std::fs::read_to_string(&exp_path).unwrap();
        let experiment = MonteCarloExperiment::parse(&text, "ci").unwrap();
        let summary = Summary {
            schema: Summary::SCHEMA.into(),
            seed: experiment.seed,
            sets: experiment.sets,
            experiment,
            shard: Shard { index: 2, count: 3 },
            set_ids: vec![1, 4],
            inputs: vec![InputFile {
                role: "experiment".into(),
                path: "experiments/ci/montecarlo.json".into(),
                sha256: "00".into(),
            }],
            base_params: Params::none(),
            geometry: "rebuilt".into(),
            geometry_rule: "rebuilt: because".into(),
            revision: "abc".into(),
            fiber_force_definition: FIBER_FORCE_DEFINITION.into(),
            nominal_bundle_means: vec![NominalBundleMean {
                posture: "flexion".into(),
                load_n: 2.9,
                bundle: "extensor_lateral".into(),
                mean_force_n: 0.25,
            }],
            nominal_solver: vec![NominalSolve {
                iterations: 30,
                max_residual_n: 1e-9,
            }],
            solver: SolverSummary {
                method: "newton".into(),
                tolerance_n: 1e-6,
                equilibrium_rule: EQUILIBRIUM_RULE.into(),
                from_fallback: 0,
                most_undetermined_nodes: 11,
                solves: 11,
                failures: 1,
                mean_iterations: 41.5,
                max_iterations: 60,
                worst_residual_n: 9e-7,
                unstable: 0,
            },
            failures: vec![FailureRecord {
                set_id: 4,
                posture: "flexion".into(),
                load_n: 5.9,
                reason: "did not converge".into(),
                scene: "failed/set-4_flexion_5.9N.json".into(),
            }],
        };
        let dir = std::env::temp_dir().join(format!("study-mc-summary-{}", std::process::id()));
        let path = dir.join("summary.json");
        crate::files::write_result(&path, &summary).unwrap();
        assert_eq!(
            crate::files::read_result::<Summary>(&path).unwrap(),
            summary
        );
        let run = RunFile {
            schema: RunFile::SCHEMA.into(),
            provenance: Provenance {
                git_revision: "abc".into(),
                command: "xtask merge a b".into(),
                lesions: Vec::new(),
            },
            wall_s: None,
            threads: None,
            merged_from: Some(vec!["a".into(), "b".into()]),
        };
        crate::files::write_result(&dir.join("run.json"), &run).unwrap();
        assert_eq!(
            crate::files::read_result::<RunFile>(&dir.join("run.json")).unwrap(),
            run
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
