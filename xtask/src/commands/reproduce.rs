//! `cargo xtask reproduce-paper`: the whole study, end to end.
//!
//! Stages that exist run; the ones that do not yet are listed, and the command then exits
//! with status 2 so that no script mistakes a partial run for a reproduction.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::network::{Loads, assemble};
use extensor_model::{SceneSolver, SolverOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::CmdResult;
use super::scene::{load_model, resolve_posture};
use crate::paths;
use crate::provenance::Provenance;
use crate::tables::Table;

/// Arguments of `cargo xtask reproduce-paper`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// An experiment file listing equilibria to compute (`experiments/equilibria.json`).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct EquilibriaExperiment {
    schema: String,
    name: String,
    #[serde(default)]
    description: String,
    models: Vec<String>,
    postures: Vec<String>,
    loads_n: Vec<f64>,
    muscles: Vec<String>,
}

/// One solved case.
#[derive(Debug, Serialize)]
struct Case {
    model: String,
    posture: String,
    load_n: f64,
    iterations: usize,
    max_residual_n: f64,
    stable: Option<bool>,
    solve_ms: f64,
    medial_tendon_n: f64,
    terminal_tendon_n: f64,
    joint_torques_nmm: std::collections::BTreeMap<String, f64>,
    fingertip_force_n: Option<[f64; 3]>,
}

/// Runs the command.
pub fn run(a: ReproduceArgs) -> CmdResult {
    let exp_path = paths::root().join("experiments/equilibria.json");
    let text =
        std::fs::read_to_string(&exp_path).map_err(|e| format!("{}: {e}", exp_path.display()))?;
    let exp: EquilibriaExperiment =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", exp_path.display()))?;
    let mut cases = Vec::new();
    for m in &exp.models {
        let model = load_model(m, None)?;
        for p in &exp.postures {
            let posture = resolve_posture(p)?;
            for &load in &exp.loads_n {
                cases.push((m.clone(), model.clone(), p.clone(), posture, load));
            }
        }
    }
    eprintln!("equilibria: {} cases", cases.len());
    let opts = SolverOptions::default();
    let solved: Vec<Result<Case, String>> = cases
        .par_iter()
        .map(|(name, model, pname, posture, load)| {
            let loads: Loads = exp.muscles.iter().map(|m| (m.clone(), *load)).collect();
            let scene = assemble(model, *posture, &loads).map_err(|e| e.to_string())?;
            let start = Instant::now();
            let eq = SceneSolver::new(&scene)
                .solve(&scene, None, &opts)
                .map_err(|e| format!("{name} {pname} {load} N: {e}"))?;
            let attach = |s: &str| {
                eq.readout
                    .structure_attachment_forces
                    .get(s)
                    .map(|f| f.norm())
                    .unwrap_or(0.0)
            };
            Ok(Case {
                model: name.clone(),
                posture: pname.clone(),
                load_n: *load,
                iterations: eq.minimum.iterations,
                max_residual_n: eq.minimum.max_residual,
                stable: eq.minimum.stable,
                solve_ms: start.elapsed().as_secs_f64() * 1e3,
                medial_tendon_n: attach("medial_tendon"),
                terminal_tendon_n: attach("terminal_tendon"),
                joint_torques_nmm: eq.readout.joint_torques.clone(),
                fingertip_force_n: eq
                    .readout
                    .fingertip
                    .as_ref()
                    .map(|f| [f.force.x, f.force.y, f.force.z]),
            })
        })
        .collect();
    let cases: Vec<Case> = solved.into_iter().collect::<Result<_, _>>()?;
    let dir = a.out.join("equilibria");
    std::fs::create_dir_all(&dir)?;
    let torque = |c: &Case, j: &str| c.joint_torques_nmm.get(j).copied().unwrap_or(f64::NAN);
    let tip = |c: &Case, k: usize| c.fingertip_force_n.map(|f| f[k]).unwrap_or(f64::NAN);
    Table::of(&cases)
        .str("model", |c| c.model.clone())
        .str("posture", |c| c.posture.clone())
        .f64("load_n", |c| c.load_n)
        .f64("medial_n", |c| c.medial_tendon_n)
        .f64("terminal_n", |c| c.terminal_tendon_n)
        .f64("mcp_flexion_torque_nmm", |c| torque(c, "mcp_flexion"))
        .f64("mcp_abduction_torque_nmm", |c| torque(c, "mcp_abduction"))
        .f64("pip_flexion_torque_nmm", |c| torque(c, "pip_flexion"))
        .f64("dip_flexion_torque_nmm", |c| torque(c, "dip_flexion"))
        .f64("tip_fx_n", |c| tip(c, 0))
        .f64("tip_fy_n", |c| tip(c, 1))
        .f64("tip_fz_n", |c| tip(c, 2))
        .u64("iterations", |c| c.iterations as u64)
        .f64("max_residual_n", |c| c.max_residual_n)
        .write_parquet(&dir.join("equilibria.parquet"))?;
    let summary = serde_json::json!({
        "experiment": exp,
        "solver": {"method": "newton", "tolerance_n": opts.tolerance},
        "cases": cases,
        "provenance": Provenance::now(),
    });
    crate::provenance::write_summary(&dir.join("summary.json"), &summary)?;
    let mut report = String::from("# extensor: reproduction of the study\n\n");
    let _ = writeln!(report, "Revision `{}`.\n", Provenance::now().git_revision);
    report.push_str("## Equilibria (experiments/equilibria.json)\n\n");
    report.push_str("| model | posture | load (N) | medial tendon (N) | terminal tendon (N) | MCP (N·mm) | PIP (N·mm) | DIP (N·mm) | fingertip force (N) | iterations | residual (N) | stable |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in &cases {
        let _ = writeln!(
            report,
            "| {} | {} | {} | {:.3} | {:.3} | {:.1} | {:.1} | {:.1} | ({:.2}, {:.2}, {:.2}) | {} | {:.2e} | {} |",
            c.model,
            c.posture,
            c.load_n,
            c.medial_tendon_n,
            c.terminal_tendon_n,
            torque(c, "mcp_flexion"),
            torque(c, "pip_flexion"),
            torque(c, "dip_flexion"),
            tip(c, 0),
            tip(c, 1),
            tip(c, 2),
            c.iterations,
            c.max_residual_n,
            match c.stable {
                Some(true) => "yes",
                Some(false) => "no (saddle)",
                None => "-",
            }
        );
    }
    report.push_str("\nTorques: positive flexes. Fingertip force: the force the fingertip exerts on the world (global frame: x distal, y dorsal, z ulnar). Not yet reproduced: identification, Monte Carlo, statistics (ANOVA, percentiles), feasible force sets.\n");
    extensor_model::error::write_atomically(&a.out.join("report.md"), report.as_bytes())?;
    eprintln!(
        "wrote {} and {}",
        dir.display(),
        a.out.join("report.md").display()
    );
    eprintln!(
        "not yet available: identification, Monte Carlo, statistics, feasible sets (later issues); \
         this run is incomplete"
    );
    Ok(ExitCode::from(2))
}
