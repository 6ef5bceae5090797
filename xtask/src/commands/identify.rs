//! `cargo xtask identify`: fit the model's free parameters to measured strains.
//!
//! Writes DIR/identification.json (parameters with their standard errors and correlations,
//! RMSE of the swarm and of the refinement, seed, swarm settings and history, the data file
//! with its hash and whether it is synthetic, measured and predicted strain per row, solver
//! figures), DIR/identified_params.json (an `extensor-params/1` file every other command
//! takes with `--params`) and the figure DIR/figures/strain_fit.{svg,png}.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_identify::data::StrainData;

use extensor_identify::refine::RefineStop;
use extensor_identify::{Identification, IdentifyExperiment, Problem, identify};
use extensor_model::SolverOptions;
use extensor_model::network::{Model, Params};
use extensor_study::files;
use extensor_study::identify::{IdentificationFile, Made};

use super::CmdResult;
use crate::paths;
use crate::progress;
use crate::provenance;
use crate::provenance::InputFile;
use extensor_figures::figures;

/// Arguments of `cargo xtask identify`.
#[derive(Args, Clone)]
pub struct IdentifyArgs {
    /// Strain data (CSV, data/strains/README.md); default: the experiment's.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// The experiment (default experiments/identify.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// Base parameter overrides applied before the free parameters (default: the
    /// experiment's, if any).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// The swarm's seed (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// The study's swarm alone, without the Levenberg-Marquardt refinement.
    #[arg(long)]
    pub no_refine: bool,
}

/// What a finished identification hands to the caller (reproduce-paper's report).
pub struct Outcome {
    /// The summary written to identification.json.
    pub summary: IdentificationFile,
    /// The identified parameter file.
    pub params_path: PathBuf,
    /// Equilibrium solves.
    pub solves: usize,
}

/// Runs the command.
pub fn run(a: IdentifyArgs) -> CmdResult {
    let outcome = execute(&a)?;
    let s = &outcome.summary;
    eprintln!(
        "identify: RMSE {:.3e} (swarm {:.3e}), {} solves, {:.1} s; wrote {} and {}",
        s.rmse,
        s.swarm.rmse,
        outcome.solves,
        s.timing.wall_s,
        a.out.join("identification.json").display(),
        outcome.params_path.display()
    );
    for p in &s.parameters {
        let se = p
            .standard_error
            .map_or(String::new(), |e| format!(" ± {e:.2e}"));
        eprintln!("  {} = {:.6}{se} {}", p.name, p.value, p.unit);
    }
    Ok(ExitCode::SUCCESS)
}

/// Everything an identification reads, checked.
pub struct Inputs {
    /// The experiment and its file.
    pub experiment: IdentifyExperiment,
    /// Input files with their hashes.
    pub files: Vec<InputFile>,
    /// The model as loaded.
    pub model: Model,
    /// The base overrides.
    pub base: Params,
    /// The strain data.
    pub data: StrainData,
}

/// Reads and checks the experiment, model, base parameters and data of `a`.
pub fn inputs(a: &IdentifyArgs) -> Result<Inputs, Box<dyn std::error::Error>> {
    let exp_path = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/identify.json"));
    let exp_name = exp_path.display().to_string();
    let mut experiment = IdentifyExperiment::parse(&paths::read_text(&exp_path)?, &exp_name)?;
    if let Some(s) = a.seed {
        experiment.seed = s;
    }
    if a.no_refine {
        experiment.refine.enabled = false;
    }
    let model_path = paths::model_in(&exp_path, "model", &experiment.model)?;
    let model = model_path.load()?;
    let params_path = a
        .params
        .clone()
        .map(Ok)
        .or_else(|| (experiment.params.as_deref()).map(|p| paths::named_in(&exp_path, "params", p)))
        .transpose()?;
    let base = match &params_path {
        Some(p) => Params::read(p)?,
        None => Params::none(),
    };
    let base_model = base.apply(
        &model,
        &params_path
            .as_ref()
            .map_or("-".into(), |p| p.display().to_string()),
    )?;
    experiment.check_against(&base_model, &exp_name)?;
    let data_path = a
        .data
        .clone()
        .map(Ok)
        .unwrap_or_else(|| paths::named_in(&exp_path, "data", &experiment.data))?;
    let muscles: Vec<&str> = model.file.muscles.iter().map(|m| m.name.as_str()).collect();
    let mut structures: Vec<&str> = model
        .file
        .strings
        .iter()
        .map(|s| s.structure.as_str())
        .collect();
    structures.sort_unstable();
    structures.dedup();
    let data = StrainData::parse(
        &paths::read_text(&data_path)?,
        &paths::shown(&data_path),
        &structures,
        &muscles,
    )?;
    let mut files = vec![
        provenance::input_file("experiment", &exp_path)?,
        model_path.input("model")?,
        provenance::input_file("data", &data_path)?,
    ];
    if let Some(p) = &params_path {
        files.push(provenance::input_file("params", p)?);
    }
    Ok(Inputs {
        experiment,
        files,
        model,
        base,
        data,
    })
}

/// Runs the identification of `a` and writes its files; returns the summary.
pub fn execute(a: &IdentifyArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let inputs = inputs(a)?;
    let synthetic = inputs.data.is_synthetic();
    let opts = SolverOptions::default();
    let problem = Problem::new(
        inputs.model.clone(),
        inputs.base.clone(),
        inputs.experiment.clone(),
        inputs.data.clone(),
        opts,
    )?;
    let settings = &problem.experiment.swarm;
    let bar = progress::bar(
        "identify",
        (settings.particles * (settings.iterations + 1)) as u64,
    );
    let id = identify(&problem, &|| bar.inc(1), |rec| {
        bar.set_message(format!("best cost {:.3e}", rec.best_cost))
    })?;
    bar.finish_and_clear();
    if let Some(r) = &id.refinement {
        if r.stop == RefineStop::StartFailed {
            eprintln!(
                "identify: warning: the refinement could not start (the swarm's best point did not solve every condition from the base model's solutions); the result is the swarm's best, unrefined"
            );
        } else if r.cost > id.swarm.best_cost {
            eprintln!(
                "identify: warning: the refined cost {:.3e} is above the swarm's {:.3e}; the result is the swarm's best, unrefined",
                r.cost, id.swarm.best_cost
            );
        }
    }
    let swarm_prediction = problem.evaluate(&id.swarm.best).map_err(|f| {
        format!(
            "the swarm's best point does not solve condition {}: {}",
            f.condition, f.reason
        )
    })?;
    let wall = start.elapsed().as_secs_f64();
    let summary = IdentificationFile::of(
        &problem,
        &id,
        &swarm_prediction,
        Made {
            synthetic,
            inputs: inputs.files.clone(),
            model: paths::shown(std::path::Path::new(&problem.model.source)),
            wall_s: wall,
            tolerance_n: opts.tolerance,
            provenance: provenance::now(),
        },
    );
    let figures_dir = a.out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|e| format!("{}: {e}", figures_dir.display()))?;
    let params_path = a.out.join("identified_params.json");
    let params_text = serde_json::to_string_pretty(&id.params)? + "\n";
    figures::strain_fit::draw(
        &figures_dir.join("strain_fit"),
        &fit_figure(&problem, &id, synthetic),
    )?;
    extensor_model::files::write_atomically(&params_path, params_text.as_bytes())?;
    files::write_result(&a.out.join("identification.json"), &summary)?;
    let solves = id.swarm_stats.solves + id.refinement.as_ref().map_or(0, |r| r.stats.solves);
    Ok(Outcome {
        summary,
        params_path,
        solves,
    })
}

fn fit_figure(
    problem: &Problem,
    id: &Identification,
    synthetic: bool,
) -> figures::strain_fit::StrainFit {
    let d = &problem.data;
    figures::strain_fit::StrainFit {
        title: format!(
            "Identification: measured vs predicted strain ({}; RMSE {:.2e})",
            if synthetic {
                "SYNTHETIC strain target"
            } else {
                d.file.as_str()
            },
            problem.rmse(&id.prediction.strains)
        ),
        points: d
            .rows
            .iter()
            .zip(&id.prediction.strains)
            .map(|(r, p)| figures::strain_fit::FitPoint {
                structure: r.structure.clone(),
                condition: d.conditions[r.condition].id.clone(),
                measured: r.strain,
                predicted: *p,
                sd: r.sd,
            })
            .collect(),
        swarm_best_cost: id.swarm.history.iter().map(|h| h.best_cost).collect(),
        refine_cost: id
            .refinement
            .as_ref()
            .map_or_else(Vec::new, |r| r.history.clone()),
    }
}
