//! `cargo xtask montecarlo`: perturbed parameter sets solved in the study's postures and
//! loads, every fibre's force read out.
//!
//! Writes DIR/montecarlo/ (or DIR/montecarlo-shard-K-of-N/ with `--shard`), complete or not
//! at all: fiber_forces.parquet, bundle_means.parquet (DESIGN.md "Results"), sets.parquet
//! (every perturbed value of every set), solves.parquet (the solver's figures of every
//! solve), summary.json (experiment, seed, inputs with their hashes, revision, how the sets
//! follow their bones (`geometry`: rebuilt or morphed, and why: [`geometry_of`]), nominal
//! forces, solver figures, failures; nothing that changes from run to run), run.json (the
//! command line, wall time, threads) and failed/ (the scene of every solve that failed, its
//! positions the drape the rule starts from: `cargo xtask solve FILE` reruns it).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::SolverOptions;
use extensor_model::network::{Model, ModelFile, Params};
use extensor_montecarlo::{Geometry, MonteCarloExperiment, SetResult, Study};
use serde_json::json;

use super::CmdResult;
use super::scene::resolve_posture;
use crate::paths;
use crate::progress;
use crate::provenance::{InputFile, Provenance, revision, write_summary};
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
    pub summary: serde_json::Value,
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

/// How the perturbed sets of `model` (as loaded from its file) follow their bones, and
/// why: rebuilt by the anatomy crate when the file is exactly what it builds, under the
/// file's `name`, on the file's own skeleton (a built-in model: data/models/full.json,
/// trivial.json, demo.json, or an unchanged copy, whatever path it gives its skeleton);
/// otherwise morphed (a user's own model, or a built-in one edited by hand, which a rebuild
/// would silently undo).
pub fn geometry_of(model: &Model) -> (Geometry, String) {
    use extensor_anatomy::compare::{Json, first_difference};
    use extensor_anatomy::models::{NAMES, build, file_text};
    let name = model.file.name.clone();
    // Results name files relative to the repository (paths::shown).
    let source = paths::shown(Path::new(&model.source));
    let morphed = |why: String| {
        (
            Geometry::Morphed,
            format!(
                "morphed: {why}, so each set's nodes keep their fraction along their bone and \
                 their distance from its surface, and its rest lengths stay those of the \
                 model's own skeleton"
            ),
        )
    };
    let built = match build(&name, &model.skeleton) {
        None => {
            return morphed(format!(
                "{} is not a model the anatomy crate builds (its name {name:?} is none of {})",
                source,
                NAMES.join(", ")
            ));
        }
        Some(Err(e)) => {
            return morphed(format!(
                "the anatomy crate's {name:?} does not build on the skeleton of {}: {e}",
                source
            ));
        }
        // The skeleton file's path is not geometry (the model's skeleton is what it was
        // built on): a copy of a built-in model elsewhere names it otherwise.
        Some(Ok(built)) => ModelFile {
            skeleton: model.file.skeleton.clone(),
            ..built
        },
    };
    if built != model.file {
        let difference = match (
            Json::parse(&file_text(&model.file)),
            Json::parse(&file_text(&built)),
        ) {
            (Ok(a), Ok(b)) => first_difference(&a, &b).map_or(String::new(), |d| format!(" ({d})")),
            _ => String::new(),
        };
        return morphed(format!(
            "{} is not what the anatomy crate's {name:?} builds on its skeleton{difference}",
            source
        ));
    }
    let rebuild: extensor_montecarlo::Rebuilder = std::sync::Arc::new(move |skeleton| {
        build(&name, skeleton)
            .expect("a name the anatomy crate builds")
            .map_err(|e| e.to_string())
    });
    (
        Geometry::Rebuilt(rebuild),
        format!(
            "rebuilt: {} is the anatomy crate's {:?}, built again on each set's skeleton, \
             its nodes at their landmarks and its pre-strain rest lengths measured there, with \
             the nominal model's element counts; parameter rest lengths are carried as their \
             change from the model's own",
            source, model.file.name
        ),
    )
}

/// Prepares the study (nominal solves included) of `a`.
pub fn study(a: &MonteCarloArgs) -> Result<(Study, Vec<InputFile>), Box<dyn std::error::Error>> {
    let (exp, exp_path) = experiment(a)?;
    let model_path = paths::model_in(&exp_path, "model", &exp.model)?;
    let model = model_path.load()?;
    let mut files = vec![InputFile::of("experiment", &exp_path)?];
    files.extend(model_inputs(&model_path, &model)?);
    let base = match &a.params {
        Some(p) => {
            files.push(InputFile::of("params", p)?);
            Params::read(p)?
        }
        None => Params::none(),
    };
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    let (geometry, _) = geometry_of(&model);
    let study = Study::new(
        model,
        base,
        exp,
        postures,
        SolverOptions::default(),
        geometry,
    )?;
    Ok((study, files))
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
    let results = study.run(&ids, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let dir = a.out.join(match a.shard {
        Some(s) => format!("montecarlo-{}", s.name()),
        None => "montecarlo".to_string(),
    });
    let stage = StageDir::begin(&dir)?;
    let summary = write_tables(&study, &results, &files, shard, stage.path())?;
    let run = json!({
        "provenance": Provenance::now(),
        "wall_s": start.elapsed().as_secs_f64(),
        "threads": rayon::current_num_threads(),
    });
    write_summary(&stage.path().join("run.json"), &run)?;
    stage.commit()?;
    Ok(Outcome {
        dir,
        solves: summary["solver"]["solves"].as_u64().unwrap_or(0) as usize,
        failures: summary["solver"]["failures"].as_u64().unwrap_or(0) as usize,
        summary,
    })
}

/// What `study`'s geometry rule is and why it was chosen, in words.
fn geometry_rule(study: &Study) -> String {
    let (rule, why) = geometry_of(&study.model);
    if rule.name() == study.geometry.name() {
        why
    } else {
        format!("{}: chosen by the caller", study.geometry.name())
    }
}

/// Writes the tables, failed scenes and summary of `results` into `dir`; returns the summary.
pub fn write_tables(
    study: &Study,
    results: &[SetResult],
    files: &[InputFile],
    shard: Shard,
    dir: &Path,
) -> Result<serde_json::Value, Box<dyn std::error::Error>> {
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
        .str("stable", |s| match s.stable {
            Some(true) => "yes".into(),
            Some(false) => "no".into(),
            None => "-".into(),
        })
        .str("start", |s| s.start.name().to_string())
        .u64("undetermined_nodes", |s| s.undetermined_nodes as u64)
        .write_parquet(&dir.join("solves.parquet"))?;
    let mut failures = Vec::new();
    for f in results.iter().flat_map(|r| r.failures.iter()) {
        let name = format!("set-{}_{}_{}N.json", f.set_id, f.posture, f.load_n);
        let path = dir.join("failed").join(&name);
        f.scene.write(&path, None)?;
        failures.push(json!({
            "set_id": f.set_id, "posture": f.posture, "load_n": f.load_n,
            "reason": f.reason, "scene": format!("failed/{name}"),
        }));
    }
    let iterations: Vec<usize> = solves.iter().map(|s| s.iterations).collect();
    let (nominal_fibers, nominal_bundles) = study.nominal_forces();
    let _ = nominal_fibers;
    let summary = json!({
        "schema": "extensor-montecarlo/1",
        "experiment": study.experiment,
        "seed": study.experiment.seed,
        "sets": study.experiment.sets,
        "shard": shard,
        "set_ids": results.iter().map(|r| r.set_id).collect::<Vec<_>>(),
        "inputs": files,
        "base_params": study.base,
        "geometry": study.geometry.name(),
        "geometry_rule": geometry_rule(study),
        "revision": revision(),
        "fiber_force_definition": "tension of the fibre string's middle element (the one whose midpoint is nearest the string's middle by rest length; the mean of two for an even count)",
        "nominal_bundle_means": nominal_bundles.iter().map(|b| json!({
            "posture": b.posture, "load_n": b.load_n, "bundle": b.bundle, "mean_force_n": b.mean_force_n
        })).collect::<Vec<_>>(),
        "nominal_solver": study.nominal.iter().flatten().map(|e| json!({
            "iterations": e.minimum.iterations, "max_residual_n": e.minimum.max_residual
        })).collect::<Vec<_>>(),
        "solver": {
            "method": "newton",
            "tolerance_n": study.opts.tolerance,
            "equilibrium_rule": "each (set, posture, load) is the equilibrium reached from the set's own drape (a cold solve, whatever the other sets; extensor_model::equilibrium); only where that did not converge, from the nominal model's solution of the same posture and load carried over to the set's bones (counted in from_fallback)",
            "from_fallback": solves.iter().filter(|s| s.start != extensor_model::Start::Drape).count(),
            "most_undetermined_nodes": solves.iter().map(|s| s.undetermined_nodes).max().unwrap_or(0),
            "solves": solves.len(),
            "failures": failures.len(),
            "mean_iterations": iterations.iter().sum::<usize>() as f64 / iterations.len().max(1) as f64,
            "max_iterations": iterations.iter().copied().max().unwrap_or(0),
            "worst_residual_n": solves.iter().map(|s| s.max_residual_n).fold(0.0, f64::max),
            "unstable": solves.iter().filter(|s| s.stable == Some(false)).count(),
        },
        "failures": failures,
    });
    write_summary(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}
