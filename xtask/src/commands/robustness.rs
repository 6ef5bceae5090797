//! `cargo xtask robustness`: how reliably the solver finds the equilibria of random parameter
//! sets.
//!
//! Draws `--sets` parameter sets (default 1,000) inside the Monte Carlo experiment's ranges
//! and as many inside ranges `--wide` times wider, solves each in the experiment's postures
//! under its loads exactly as the Monte Carlo does (its geometry rebuilt on the set's bones
//! for a built-in model, else morphed; from the set's own drape, the rule of one
//! equilibrium per question, then from the nominal solution carried to the set's bones),
//! and writes DIR/robustness/ (complete or not at all):
//! solves.parquet (one row per solve: range, set, posture, load, converged (a boolean),
//! iterations, residual, stable (`yes`/`no`/`-`), start, reason), summary.json (the geometry rule; per range: sets drawn, sets
//! refused as impossible fingers with the reason, solves, converged, iteration percentiles,
//! worst residual, unstable solves and those taken from the fallback, every failure with its
//! scene file), failed/ (the scene of every failed solve,
//! its positions the drape), and the figure DIR/figures/robustness.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_study::files::write_result;
use extensor_study::robustness::{RobustnessExperiment, SolveRow, robustness};

use super::CmdResult;
use super::montecarlo::MonteCarloArgs;
use crate::progress;
use crate::provenance;
use crate::stage::StageDir;
use crate::tables::Table;
use extensor_figures::figures;

/// Arguments of `cargo xtask robustness`.
#[derive(Args)]
pub struct RobustnessArgs {
    /// The Monte Carlo experiment whose ranges, postures and loads are used (default
    /// experiments/montecarlo.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// Base parameters (default: the model as shipped).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Sets per range.
    #[arg(long, default_value_t = 1000)]
    pub sets: usize,
    /// How much wider the second range is than the experiment's (0: no second range).
    #[arg(long, default_value_t = 2.0)]
    pub wide: f64,
    /// Seed (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(a: RobustnessArgs) -> CmdResult {
    let start = Instant::now();
    let exp = RobustnessExperiment {
        sets: a.sets,
        wide: a.wide,
    };
    exp.check().map_err(|e| format!("--{e}"))?;
    let mc_args = MonteCarloArgs {
        experiment: a.experiment.clone(),
        params: a.params.clone(),
        sets: Some(a.sets),
        seed: a.seed,
        out: a.out.clone(),
        allow_failures: true,
        shard: None,
    };
    let (study, files) = super::montecarlo::study(&mc_args)?;
    let bar = progress::bar("robustness", 0);
    let o = robustness(&study, &exp, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    for r in &o.ranges {
        let s = r.summary();
        let it = &s.iterations;
        eprintln!(
            "robustness {}: {} sets ({} refused as impossible), {} solves converged, {} failed; iterations mean {:.0}, median {:.0}, 99th percentile {:.0}, max {:.0}; worst residual {:.2e} N",
            r.range,
            s.sets,
            s.refused.len(),
            s.converged,
            s.failed,
            it.mean,
            it.median.unwrap_or(f64::NAN),
            it.p99.unwrap_or(f64::NAN),
            it.max.unwrap_or(f64::NAN),
            s.worst_residual_n
        );
    }
    let dir = a.out.join("robustness");
    let stage = StageDir::begin(&dir)?;
    for f in o.ranges.iter().flat_map(|r| &r.failures) {
        f.scene.write(&stage.path().join(&f.file), None)?;
    }
    write_solves(&o.solve_rows(), &stage.path().join("solves.parquet"))?;
    let summary = o.summary(files, start.elapsed().as_secs_f64(), provenance::now());
    write_result(&stage.path().join("summary.json"), &summary)?;
    stage.commit()?;
    let figdir = a.out.join("figures");
    std::fs::create_dir_all(&figdir).map_err(|e| format!("{}: {e}", figdir.display()))?;
    figures::robustness::draw(
        &figdir.join("robustness"),
        &figures::robustness::RobustnessFigure {
            title: format!(
                "Solver robustness: {} random parameter sets per range, {} postures x {} loads",
                a.sets,
                o.postures.len(),
                o.loads_n.len()
            ),
            groups: o
                .ranges
                .iter()
                .map(|r| {
                    (
                        r.range.to_string(),
                        r.iterations()
                            .iter()
                            .map(|&i| i as u32)
                            .collect::<Vec<u32>>(),
                        r.residuals(),
                        r.failures.len(),
                    )
                })
                .collect(),
        },
    )?;
    eprintln!(
        "robustness: {:.1} s; wrote {}",
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The solves table; `stable` and `start` stay text (`yes`/`no`/`-`, `drape`/`given`/`-`)
/// because the table has no column of optional booleans.
fn write_solves(
    rows: &[&SolveRow],
    path: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    Table::of(rows)
        .str("range", |r| r.range.to_string())
        .u64("set_id", |r| r.set_id as u64)
        .str("posture", |r| r.posture.clone())
        .f64("load_n", |r| r.load_n)
        .bool("converged", |r| r.converged)
        .u64("iterations", |r| r.iterations as u64)
        .f64("max_residual_n", |r| r.max_residual_n)
        .str("stable", |r| {
            match r.stable {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            }
            .into()
        })
        .str("start", |r| r.start.map_or("-", |s| s.name()).into())
        .str("reason", |r| r.reason.clone().unwrap_or_default())
        .write_parquet(path)
}
