//! `cargo xtask moment-arms`: each muscle's moment arm about MCP, PIP and DIP over a range
//! of postures, by torque over force and by tendon excursion (virtual work).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_figures::figures::moment_arms::{MomentArmFigure, MomentArmPoint, draw_svg};
use extensor_model::SolverOptions;
use extensor_model::moment_arm::{MomentArm, moment_arms};
use extensor_model::skeleton::{Joint, Posture};
use extensor_study::files::{self, Provenance, ResultFile};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::CmdResult;
use super::scene::{load_model, resolve_posture};
use crate::provenance;
use crate::tables::Table;

/// Arguments of `cargo xtask moment-arms`.
#[derive(Args)]
pub struct MomentArmArgs {
    /// Model name or path.
    #[arg(long)]
    pub model: String,
    /// Muscles, comma-separated (default: every muscle of the model).
    #[arg(long)]
    pub muscles: Option<String>,
    /// Force of the muscle, pulling alone (N).
    #[arg(long, default_value_t = 2.9)]
    pub force: f64,
    /// Posture of the joints that are not swept: a name, or MCP,PIP,DIP or MCP,PIP,DIP,ABD in
    /// degrees.
    #[arg(long, default_value = "extension", allow_hyphen_values = true)]
    pub base: String,
    /// Spacing of the swept joint angles (deg).
    #[arg(long, default_value_t = 10.0)]
    pub step: f64,
    /// Central-difference step for the excursion (deg).
    #[arg(long, default_value_t = 0.5)]
    pub h: f64,
    /// Parameter overrides.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/moment_arms")]
    pub out: PathBuf,
    /// Lesions of the model.
    #[command(flatten)]
    pub lesions: super::scene::LesionArgs,
}

/// The swept joints and their ranges (deg).
const SWEEPS: [(Joint, f64); 3] = [
    (Joint::McpFlexion, 90.0),
    (Joint::PipFlexion, 90.0),
    (Joint::DipFlexion, 80.0),
];

/// Runs the command.
pub fn run(a: MomentArmArgs) -> CmdResult {
    if !(a.step > 0.0 && a.h > 0.0 && a.force > 0.0) {
        return Err("--step, --h and --force must be > 0".into());
    }
    let lesions = a.lesions.read()?;
    let model = load_model(&a.model, a.params.as_ref())?;
    let base = resolve_posture(&a.base)?;
    // Adhesions are pinned in the sweeps' base posture (or the lesion file's).
    let (model, _) = lesions.apply(model, Some(base))?;
    let muscles: Vec<String> = match &a.muscles {
        Some(list) => list.split(',').map(|s| s.trim().to_string()).collect(),
        None => model.file.muscles.iter().map(|m| m.name.clone()).collect(),
    };
    for m in &muscles {
        if !model.file.muscles.iter().any(|x| &x.name == m) {
            return Err(format!("--muscles: the model has no muscle {m:?}").into());
        }
    }
    let mut tasks = Vec::new();
    for m in &muscles {
        for (joint, max) in SWEEPS {
            let n = (max / a.step).floor() as usize;
            for k in 0..=n {
                tasks.push((m.clone(), joint, k as f64 * a.step));
            }
        }
    }
    let opts = SolverOptions::default();
    let results: Vec<Result<MomentArm, String>> = tasks
        .par_iter()
        .map(|(m, joint, deg)| {
            let posture = joint.with_angle(base, *deg);
            moment_arms(&model, posture, m, a.force, &[*joint], a.h, &opts)
                .map(|mut v| v.remove(0))
                .map_err(|e| format!("{m} at {joint} = {deg} deg: {e}"))
        })
        .collect();
    // A posture where the equilibrium is not found is left out of the table and listed in
    // the summary; the command then exits with status 3.
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    for r in results {
        match r {
            Ok(row) => rows.push(row),
            Err(e) => failed.push(e),
        }
    }
    if rows.is_empty() {
        return Err(format!("no equilibrium found; first failure: {}", failed[0]).into());
    }
    let angle = |r: &MomentArm| r.joint.angle(&r.posture);
    std::fs::create_dir_all(&a.out)?;
    let table = Table::of(&rows)
        .str("model", |_| model.file.name.clone())
        .str("muscle", |r| r.muscle.clone())
        .str("joint", |r| r.joint.to_string())
        .f64("angle_deg", angle)
        .f64("mcp_deg", |r| r.posture.mcp)
        .f64("pip_deg", |r| r.posture.pip)
        .f64("dip_deg", |r| r.posture.dip)
        .f64("abd_deg", |r| r.posture.abd)
        .f64("moment_arm_torque_mm", |r| r.by_torque_mm)
        .f64("moment_arm_excursion_mm", |r| r.by_excursion_mm)
        .f64("moment_arm_energy_mm", |r| r.by_energy_mm);
    let parquet = a
        .out
        .join(format!("{}_moment_arms.parquet", model.file.name));
    table.write_parquet(&parquet)?;
    let summary = MomentArmSummary {
        schema: MomentArmSummary::SCHEMA.into(),
        model: model.file.name.clone(),
        force_n: a.force,
        base_posture: base,
        step_deg: a.step,
        difference_step_deg: a.h,
        solver_tolerance_n: opts.tolerance,
        rows: rows.len(),
        failed: failed.clone(),
        max_abs_difference_torque_vs_excursion_mm: rows
            .iter()
            .map(|r| (r.by_torque_mm - r.by_excursion_mm).abs())
            .fold(0.0, f64::max),
        provenance: provenance::with_lesions(&lesions),
    };
    files::write_result(
        &a.out.join(format!("{}_moment_arms.json", model.file.name)),
        &summary,
    )?;
    let svg = a.out.join(format!("{}_moment_arms.svg", model.file.name));
    let figure = MomentArmFigure {
        model: model.file.name.clone(),
        joints: SWEEPS
            .iter()
            .map(|(j, max)| (j.to_string(), *max))
            .collect(),
        muscles: muscles.clone(),
        points: rows
            .iter()
            .map(|r| MomentArmPoint {
                muscle: r.muscle.clone(),
                joint: r.joint.to_string(),
                angle_deg: angle(r),
                by_torque_mm: r.by_torque_mm,
                by_excursion_mm: r.by_excursion_mm,
            })
            .collect(),
    };
    draw_svg(&svg, &figure)?;
    eprintln!(
        "wrote {}, {} and {}",
        parquet.display(),
        svg.display(),
        a.out
            .join(format!("{}_moment_arms.json", model.file.name))
            .display()
    );
    if !failed.is_empty() {
        for f in &failed {
            eprintln!("not converged, left out of the table: {f}");
        }
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// DIR/MODEL_moment_arms.json: how the moment-arm table was made and how far the two
/// methods differ. Fields in alphabetical order, as the file lists its keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentArmSummary {
    /// The posture of the joints not swept (deg).
    pub base_posture: Posture,
    /// The step of the central differences (deg).
    pub difference_step_deg: f64,
    /// The postures where no equilibrium was found, with why.
    pub failed: Vec<String>,
    /// The muscle's force (N).
    pub force_n: f64,
    /// The largest difference between the torque and the excursion moment arm (mm).
    pub max_abs_difference_torque_vs_excursion_mm: f64,
    /// The model's name.
    pub model: String,
    /// How the file was made.
    pub provenance: Provenance,
    /// Rows of the table.
    pub rows: usize,
    /// `extensor-moment-arms/1`.
    pub schema: String,
    /// The equilibrium tolerance (N).
    pub solver_tolerance_n: f64,
    /// The spacing of the swept angles (deg).
    pub step_deg: f64,
}

impl ResultFile for MomentArmSummary {
    const SCHEMA: &'static str = "extensor-moment-arms/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}
