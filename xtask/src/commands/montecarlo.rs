//! `cargo xtask montecarlo`: perturbed parameter sets solved in the study's postures and
//! loads, every fibre's force read out.
//!
//! Writes DIR/montecarlo/ (or DIR/montecarlo-shard-K-of-N/ with `--shard`), complete or not
//! at all: fiber_forces.parquet, bundle_means.parquet, sets.parquet
//! (every perturbed value of every set), solves.parquet (the solver's figures of every
//! solve), summary.json (experiment, seed, inputs with their hashes, revision, how the sets
//! follow their bones (`geometry`: rebuilt or morphed, and why:
//! [`extensor_study::montecarlo::geometry_of`]), nominal
//! forces, solver figures, failures; nothing that changes from run to run), run.json (the
//! command line, wall time, threads) and failed/ (the scene of every solve that failed, its
//! positions the drape the rule starts from: `cargo xtask solve FILE` reruns it).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::network::{Model, Params};
use extensor_montecarlo::{MonteCarloExperiment, SetResult, Study};
use extensor_study::files::{self, ResultFile};
use extensor_study::montecarlo;
/// A solve that failed, as the summary records it (the robustness summary's record).
pub use extensor_study::robustness::FailureRecord;
use serde::{Deserialize, Serialize};

use super::CmdResult;
use super::scene::resolve_posture;
use crate::paths;
use crate::progress;
use crate::provenance;
use crate::provenance::{InputFile, Provenance, revision};
use crate::stage::{Shard, StageDir};
use crate::tables::Table;

/// Arguments of `cargo xtask montecarlo`.
#[derive(Args, Clone)]
pub struct MonteCarloArgs {
    /// The experiment (default experiments/montecarlo.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// Base parameters the sets are drawn about (default: the model as shipped).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Number of sets (default: the experiment's).
    #[arg(long)]
    pub sets: Option<usize>,
    /// Seed (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Exit 0 even if some solves failed (they are still listed and saved).
    #[arg(long)]
    pub allow_failures: bool,
    /// Run only shard K of N (sets dealt round-robin); merge the parts with `cargo xtask merge`.
    #[arg(long)]
    pub shard: Option<Shard>,
}

/// What a finished run hands to its caller.
pub struct Outcome {
    /// The folder written.
    pub dir: PathBuf,
    /// Solves done (converged) and failed.
    pub solves: usize,
    /// Failed solves.
    pub failures: usize,
    /// The summary.
    pub summary: Summary,
}

/// Runs the command.
pub fn run(a: MonteCarloArgs) -> CmdResult {
    let start = Instant::now();
    let o = execute(&a)?;
    eprintln!(
        "montecarlo: {} solves, {} failed, {:.1} s; wrote {}",
        o.solves,
        o.failures,
        start.elapsed().as_secs_f64(),
        o.dir.display()
    );
    if o.failures > 0 && !a.allow_failures {
        eprintln!(
            "{} solves failed (listed in {}/summary.json, scenes in {}/failed/); --allow-failures accepts them",
            o.failures,
            o.dir.display(),
            o.dir.display()
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// Reads the experiment with the command line's overrides; errors name the file and key.
pub fn experiment(
    a: &MonteCarloArgs,
) -> Result<(MonteCarloExperiment, PathBuf), Box<dyn std::error::Error>> {
    let path = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/montecarlo.json"));
    let mut exp =
        MonteCarloExperiment::parse(&paths::read_text(&path)?, &path.display().to_string())?;
    if let Some(n) = a.sets {
        if n == 0 || n > extensor_montecarlo::experiment::MAX_SETS {
            return Err(format!(
                "--sets {n}: must be between 1 and {}",
                extensor_montecarlo::experiment::MAX_SETS
            )
            .into());
        }
        exp.sets = n;
    }
    if let Some(s) = a.seed {
        exp.seed = s;
    }
    Ok((exp, path))
}

/// The files a study of the model `model_path` (loaded as `model`) reads besides its
/// experiment and parameters: the model, the skeleton it names (none when inlined) and the
/// postures.
pub fn model_inputs(
    model_path: &paths::ModelRef,
    model: &Model,
) -> Result<Vec<InputFile>, Box<dyn std::error::Error>> {
    let mut files = vec![model_path.input("model")?];
    files.extend(model_path.skeleton_input(model)?);
    files.push(paths::postures_input());
    Ok(files)
}

/// How the perturbed sets of `model` follow their bones, and why
/// ([`montecarlo::geometry_of`]), the model's file named relative to the repository.
pub fn geometry_of(model: &Model) -> (extensor_montecarlo::Geometry, String) {
    montecarlo::geometry_of(model, &paths::shown(Path::new(&model.source)))
}

/// The study of `exp` on `model` about `base` (nominal solves included), its postures
/// resolved by name or angles: what a run and a merge of its shards both prepare.
pub fn study_of(
    model: Model,
    base: Params,
    exp: MonteCarloExperiment,
) -> Result<Study, Box<dyn std::error::Error>> {
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    // Results name files relative to the repository.
    let source = paths::shown(Path::new(&model.source));
    Ok(montecarlo::study(model, base, exp, postures, &source)?)
}

/// Prepares the study (nominal solves included) of `a`.
pub fn study(a: &MonteCarloArgs) -> Result<(Study, Vec<InputFile>), Box<dyn std::error::Error>> {
    let (exp, exp_path) = experiment(a)?;
    let model_path = paths::model_in(&exp_path, "model", &exp.model)?;
    let model = model_path.load()?;
    let mut files = vec![provenance::input_file("experiment", &exp_path)?];
    files.extend(model_inputs(&model_path, &model)?);
    let base = match &a.params {
        Some(p) => {
            files.push(provenance::input_file("params", p)?);
            Params::read(p)?
        }
        None => Params::none(),
    };
    Ok((study_of(model, base, exp)?, files))
}

/// Runs the Monte Carlo of `a` and writes its folder.
pub fn execute(a: &MonteCarloArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let shard = a.shard.unwrap_or(Shard::ALL);
    let (study, files) = study(a)?;
    let ids: Vec<usize> = (0..study.experiment.sets)
        .filter(|&k| shard.owns(k))
        .collect();
    let bar = progress::bar("montecarlo", ids.len() as u64);
    let results = montecarlo::run(&study, &ids, &|done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let dir = a.out.join(match a.shard {
        Some(s) => format!("montecarlo-{}", s.name()),
        None => "montecarlo".to_string(),
    });
    let stage = StageDir::begin(&dir)?;
    let summary = write_tables(&study, &results, &files, shard, stage.path())?;
    files::write_result(
        &stage.path().join("run.json"),
        &RunFile {
            schema: RunFile::SCHEMA.into(),
            provenance: provenance::now(),
            wall_s: Some(start.elapsed().as_secs_f64()),
            threads: Some(rayon::current_num_threads()),
            merged_from: None,
        },
    )?;
    stage.commit()?;
    Ok(Outcome {
        dir,
        solves: summary.solver.solves,
        failures: summary.solver.failures,
        summary,
    })
}

/// Writes the tables, failed scenes and summary of `results` into `dir`; returns the summary.
pub fn write_tables(
    study: &Study,
    results: &[SetResult],
    files: &[InputFile],
    shard: Shard,
    dir: &Path,
) -> Result<Summary, Box<dyn std::error::Error>> {
    let fibers: Vec<_> = results.iter().flat_map(|r| r.fibers.iter()).collect();
    Table::of(&fibers)
        .u64("set_id", |f| f.set_id as u64)
        .str("posture", |f| f.posture.clone())
        .f64("load_n", |f| f.load_n)
        .str("structure", |f| f.structure.clone())
        .u64("fiber", |f| f.fiber as u64)
        .f64("force_n", |f| f.force_n)
        .write_parquet(&dir.join("fiber_forces.parquet"))?;
    let bundles: Vec<_> = results.iter().flat_map(|r| r.bundles.iter()).collect();
    Table::of(&bundles)
        .u64("set_id", |b| b.set_id as u64)
        .str("posture", |b| b.posture.clone())
        .f64("load_n", |b| b.load_n)
        .str("bundle", |b| b.bundle.clone())
        .f64("mean_force_n", |b| b.mean_force_n)
        .write_parquet(&dir.join("bundle_means.parquet"))?;
    let sets: Vec<(usize, &extensor_montecarlo::Perturbed)> = results
        .iter()
        .flat_map(|r| r.perturbed.iter().map(move |p| (r.set_id, p)))
        .collect();
    Table::of(&sets)
        .u64("set_id", |(s, _)| *s as u64)
        .str("quantity", |(_, p)| p.quantity.name())
        .str("unit", |(_, p)| p.quantity.unit().to_string())
        .f64("nominal", |(_, p)| p.nominal)
        .f64("delta", |(_, p)| p.delta)
        .f64("value", |(_, p)| p.value())
        .write_parquet(&dir.join("sets.parquet"))?;
    let solves: Vec<_> = results.iter().flat_map(|r| r.stats.iter()).collect();
    Table::of(&solves)
        .u64("set_id", |s| s.set_id.unwrap_or(0) as u64)
        .str("posture", |s| s.posture.clone())
        .f64("load_n", |s| s.load_n)
        .u64("iterations", |s| s.iterations as u64)
        .f64("max_residual_n", |s| s.max_residual_n)
        .opt_bool("stable", |s| s.stable)
        .str("start", |s| s.start.name().to_string())
        .u64("undetermined_nodes", |s| s.undetermined_nodes as u64)
        .write_parquet(&dir.join("solves.parquet"))?;
    let mut failures = Vec::new();
    for f in results.iter().flat_map(|r| r.failures.iter()) {
        let name = format!("set-{}_{}_{}N.json", f.set_id, f.posture, f.load_n);
        let path = dir.join("failed").join(&name);
        f.scene.write(&path, None)?;
        failures.push(FailureRecord {
            set_id: f.set_id,
            posture: f.posture.clone(),
            load_n: f.load_n,
            reason: f.reason.clone(),
            scene: format!("failed/{name}"),
        });
    }
    let iterations: Vec<usize> = solves.iter().map(|s| s.iterations).collect();
    let (_, nominal_bundles) = study.nominal_forces();
    let source = paths::shown(Path::new(&study.model.source));
    let summary = Summary {
        schema: Summary::SCHEMA.into(),
        experiment: study.experiment.clone(),
        seed: study.experiment.seed,
        sets: study.experiment.sets,
        shard,
        set_ids: results.iter().map(|r| r.set_id).collect(),
        inputs: files.to_vec(),
        base_params: study.base.clone(),
        geometry: study.geometry.name().to_string(),
        geometry_rule: montecarlo::geometry_rule(study, &source),
        revision: revision(),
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
            from_fallback: solves
                .iter()
                .filter(|s| s.start != extensor_model::Start::Drape)
                .count(),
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
    };
    files::write_result(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}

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
const FIBER_FORCE_DEFINITION: &str = "tension of the fibre string's middle element (the one whose midpoint is nearest the string's middle by rest length; the mean of two for an even count)";

/// Which equilibrium each solve is, as the summary records it.
const EQUILIBRIUM_RULE: &str = "each (set, posture, load) is the equilibrium reached from the set's own drape (a cold solve, whatever the other sets; extensor_model::equilibrium); only where that did not converge, from the nominal model's solution of the same posture and load carried over to the set's bones (counted in from_fallback)";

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
        let exp_path = paths::checkout().join("experiments/ci/montecarlo.json");
        let experiment =
            MonteCarloExperiment::parse(&paths::read_text(&exp_path).unwrap(), "ci").unwrap();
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
        let dir = std::env::temp_dir().join(format!("xtask-mc-summary-{}", std::process::id()));
        let path = dir.join("summary.json");
        files::write_result(&path, &summary).unwrap();
        assert_eq!(files::read_result::<Summary>(&path).unwrap(), summary);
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
        files::write_result(&dir.join("run.json"), &run).unwrap();
        assert_eq!(
            files::read_result::<RunFile>(&dir.join("run.json")).unwrap(),
            run
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
