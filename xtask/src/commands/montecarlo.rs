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
/// The Monte Carlo's result files.
pub use extensor_study::montecarlo::summary::{RunFile, Summary};
use extensor_study::robustness::FailureRecord;
use extensor_study::shard::Shard;

use super::CmdResult;
use super::scene::resolve_posture;
use crate::paths;
use crate::progress;
use crate::provenance;
use crate::provenance::{InputFile, revision};
use crate::stage::StageDir;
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
    let source = paths::shown(Path::new(&study.model.source));
    let summary = Summary::of(study, results, files, shard, failures, revision(), &source);
    files::write_result(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}
