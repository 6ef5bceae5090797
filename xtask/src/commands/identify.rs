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
use extensor_identify::{Identification, Problem};
use extensor_model::SolverOptions;
use extensor_study::files;
/// Everything an identification reads, checked.
pub use extensor_study::identify::run::Inputs;
use extensor_study::identify::run::{self, Overrides};
use extensor_study::identify::{IdentificationFile, Made};

use super::CmdResult;
use crate::paths;
use crate::progress;
use crate::provenance;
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

/// Reads and checks the experiment, model, base parameters and data of `a`.
pub fn inputs(a: &IdentifyArgs) -> Result<Inputs, Box<dyn std::error::Error>> {
    let experiment = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/identify.json"));
    let overrides = Overrides {
        data: a.data.clone(),
        params: a.params.clone(),
        seed: a.seed,
        no_refine: a.no_refine,
    };
    Ok(Inputs::read(&experiment, &overrides)?)
}

/// Runs the identification of `a` and writes its files; returns the summary.
pub fn execute(a: &IdentifyArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let inputs = inputs(a)?;
    let synthetic = inputs.data.is_synthetic();
    let opts = SolverOptions::default();
    let bar = progress::bar("identify", inputs.evaluations() as u64);
    let run = run::run(&inputs, opts, &|| bar.inc(1), |best| {
        bar.set_message(format!("best cost {best:.3e}"))
    })?;
    bar.finish_and_clear();
    for w in &run.warnings {
        eprintln!("identify: warning: {w}");
    }
    let (problem, id) = (&run.problem, &run.identification);
    let summary = IdentificationFile::of(
        problem,
        id,
        &run.swarm_prediction,
        Made {
            synthetic,
            inputs: inputs.files.clone(),
            model: paths::shown(std::path::Path::new(&problem.model.source)),
            wall_s: start.elapsed().as_secs_f64(),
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
        &fit_figure(problem, id, synthetic),
    )?;
    extensor_model::files::write_atomically(&params_path, params_text.as_bytes())?;
    files::write_result(&a.out.join("identification.json"), &summary)?;
    Ok(Outcome {
        summary,
        params_path,
        solves: run.solves(),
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
