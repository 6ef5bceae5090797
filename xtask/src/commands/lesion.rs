//! `cargo xtask lesion`: a lesioned model against the intact one, side by side under the
//! study's loads (the comparison is `extensor_study::lesion`; this writes its files).
//!
//! Writes DIR (complete or not at all): lesion.json (`extensor-lesion-report/1`: what the
//! lesions did, the tendon forces and joint torques of each muscle alone and all together
//! per posture, the moment arms, the feasible sets, provenance), lesioned_model.json (the
//! lesioned network as a self-contained model file), report.md, and figures/: the feasible
//! tendon and fingertip force sets of both models, and both networks at every posture.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_model::SolverOptions;
use extensor_model::lesion::apply;
use extensor_model::network::Loads;
use extensor_study::feasible::FeasibleExperiment;
use extensor_study::files::write_result;
use extensor_study::lesion::{Figures, LesionInputs, compare, free_postures};

use super::CmdResult;
use super::draw::{Drawn, draw_model};
use super::feasible::{FigureAxes, draw_sets};
use super::scene::{LesionArgs, load_model, resolve_posture};
use crate::paths;
use crate::progress;
use crate::provenance;
use crate::stage::StageDir;

/// Arguments of `cargo xtask lesion`.
#[derive(Args)]
pub struct LesionCmdArgs {
    /// Model name or path.
    #[arg(long, default_value = "full")]
    pub model: String,
    /// Parameter overrides (applied before the lesions).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// The lesions (at least one).
    #[command(flatten)]
    pub lesions: LesionArgs,
    /// The experiment whose postures, muscles and tendons the comparison uses (default
    /// experiments/feasible.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// The load of each muscle (N; default the experiment's first).
    #[arg(long)]
    pub load: Option<f64>,
    /// Output folder (default results/lesion/NAME, NAME the lesion file's name).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Width of the pictures (px).
    #[arg(long, default_value_t = 1400)]
    pub width: u32,
    /// Passive joint moments of the free posture: the built-in kamper2002 or a passive file.
    #[arg(long, default_value = "kamper2002")]
    pub passive: String,
    /// Where the free-posture solves start: a posture name or `MCP,PIP,DIP[,ABD]` (deg).
    #[arg(long, default_value = "extension", allow_hyphen_values = true)]
    pub start: String,
}

/// Runs the command.
pub fn run(a: LesionCmdArgs) -> CmdResult {
    let set = a.lesions.read()?;
    if set.is_empty() {
        return Err("lesion: give at least one --lesion SPEC or a --lesions FILE".into());
    }
    let exp_path = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/feasible.json"));
    let exp = FeasibleExperiment::read(&exp_path)?;
    let load_n = match a.load {
        Some(n) if !(n.is_finite() && n > 0.0) => {
            return Err(format!("--load {n}: must be a finite force > 0 N").into());
        }
        Some(n) => n,
        None => *exp
            .loads_n
            .first()
            .ok_or_else(|| format!("{}: key `loads_n` is empty", exp_path.display()))?,
    };
    let mut files = vec![provenance::input_file("experiment", &exp_path)?];
    let (passive_model, passive_input) = super::posture::passive(&a.passive)?;
    files.push(passive_input);
    let model_ref = paths::model(&a.model);
    files.push(model_ref.input("model")?);
    if let Some(p) = &a.params {
        files.push(provenance::input_file("params", p)?);
    }
    if let Some((_, p)) = &set.file {
        files.push(provenance::input_file("lesions", p)?);
    }
    let intact = load_model(&a.model, a.params.as_ref())?;
    let at = set.pinned_at(&intact, None);
    let option = if set.file.is_some() {
        "--lesions/--lesion"
    } else {
        "--lesion"
    };
    let lesioned = apply(&intact, &set.lesions, at).map_err(|e| format!("{option}: {e}"))?;
    for m in &lesioned.record.detached_muscles {
        eprintln!("note: {m} is detached by the lesions: it is left out of the lesioned side");
    }
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    let (name, description, source) = match &set.file {
        Some((f, _)) => (f.name.clone(), f.description.clone(), f.source.clone()),
        None => ("lesions".to_string(), String::new(), String::new()),
    };
    let inputs = LesionInputs {
        intact: &intact,
        lesioned: &lesioned,
        postures: &postures,
        muscles: &exp.muscles,
        load_n,
        medial: &exp.medial,
        terminal: &exp.terminal,
        options: SolverOptions::default(),
    };
    let bar = progress::bar("lesion", 0);
    let c = compare(&inputs, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    let start = resolve_posture(&a.start).map_err(|e| format!("--start: {e}"))?;
    let free = free_postures(&inputs, &passive_model, start);
    let mut report = c.report(
        &name,
        &description,
        &source,
        &intact.file.name,
        &lesioned.record,
        &inputs,
        files,
        provenance::with_lesions(&set),
    );
    report.free_posture = free.rows;
    report.free_posture_note = free.note;
    report.failures.extend(free.failures);
    report.solves += free.solves;

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| paths::default_file("results/lesion").join(&name));
    let stage = StageDir::begin(&dir)?;
    write_result(&stage.path().join("lesion.json"), &report)?;
    let exported = serde_json::to_string_pretty(&lesioned.model.self_contained())? + "\n";
    extensor_model::files::write_atomically(
        &stage.path().join("lesioned_model.json"),
        exported.as_bytes(),
    )?;
    let figdir = stage.path().join("figures");
    let groups: Vec<_> = c.intact.iter().chain(&c.lesioned).cloned().collect();
    draw_sets(
        &figdir,
        ["feasible_tendon", "feasible_fingertip"],
        &format!("intact vs lesioned ({})", set.specs().join(", ")),
        &FigureAxes {
            postures: &exp.postures,
            models: &["intact".to_string(), "lesioned".to_string()],
            loads_n: &[load_n],
        },
        &groups,
    )?;
    draw_moment_arms(&figdir, &report.moment_arms, &postures)?;
    let mut figures = Figures {
        tendon: Some("figures/feasible_tendon".into()),
        fingertip: Some("figures/feasible_fingertip".into()),
        moment_arms: Some("figures/moment_arms".into()),
        ..Figures::default()
    };
    let all: Loads = exp.muscles.iter().map(|m| (m.clone(), load_n)).collect();
    let (kept, _) = lesioned.loads(&all);
    for (pname, posture) in &postures {
        let tag = pname.replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "-");
        for (side, model, loads) in [
            ("intact", &intact, &all),
            ("lesioned", &lesioned.model, &kept),
        ] {
            // An adhered model is drawn whole, as it is solved (see `compare`).
            let adhered = side == "lesioned" && lesioned.record.pinned_at.is_some();
            let restricted = if adhered {
                (*model).clone()
            } else {
                model.restricted_to(&loads.keys().cloned().collect::<Vec<_>>())
            };
            draw_model(&Drawn {
                model: &restricted,
                posture_name: pname,
                posture: *posture,
                loads,
                params: a.params.as_deref(),
                extra: (side == "lesioned").then(|| format!("lesions: {}", set.specs().join(", "))),
                dir: &figdir,
                stem: &format!("{side}_{tag}"),
                width: a.width,
            })?;
        }
        figures.pictures.push((
            pname.clone(),
            format!("figures/intact_{tag}"),
            format!("figures/lesioned_{tag}"),
        ));
    }
    let md = report.markdown(&figures);
    extensor_model::files::write_atomically(&stage.path().join("report.md"), md.as_bytes())?;
    stage.commit()?;
    eprintln!(
        "lesion {name}: {} equilibria, worst residual {:.1e} N, {} failed; wrote {}",
        report.solves,
        report.worst_residual_n,
        report.failures.len(),
        dir.display()
    );
    if !report.failures.is_empty() {
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// The moment arms of both models against each joint's angle in the postures (lines by
/// torque over force, crosses by excursion): figures/moment_arms.svg.
fn draw_moment_arms(
    dir: &std::path::Path,
    rows: &[extensor_study::lesion::ArmRow],
    postures: &[(String, extensor_model::skeleton::Posture)],
) -> Result<(), Box<dyn std::error::Error>> {
    use extensor_figures::figures::moment_arms::{MomentArmFigure, MomentArmPoint, draw_svg};
    use extensor_model::skeleton::Joint;
    let mut points = Vec::new();
    let mut muscles: Vec<String> = Vec::new();
    for r in rows {
        let Some(posture) = postures.iter().find(|(n, _)| *n == r.posture).map(|p| p.1) else {
            continue;
        };
        let Some(joint) = Joint::FLEXION
            .into_iter()
            .find(|j| j.to_string() == r.joint)
        else {
            continue;
        };
        for (side, arm, excursion) in [
            ("intact", r.intact_mm, r.intact_excursion_mm),
            ("lesioned", r.lesioned_mm, r.lesioned_excursion_mm),
        ] {
            let (Some(arm), Some(excursion)) = (arm, excursion) else {
                continue;
            };
            let name = format!("{} {side}", r.muscle);
            if !muscles.contains(&name) {
                muscles.push(name.clone());
            }
            points.push(MomentArmPoint {
                muscle: name,
                joint: r.joint.clone(),
                angle_deg: joint.angle(&posture),
                by_torque_mm: arm,
                by_excursion_mm: excursion,
            });
        }
    }
    let max = |j: Joint| {
        postures
            .iter()
            .map(|(_, p)| j.angle(p))
            .fold(0.0, f64::max)
            .max(1.0)
            + 5.0
    };
    draw_svg(
        &dir.join("moment_arms.svg"),
        &MomentArmFigure {
            model: "intact vs lesioned".into(),
            joints: Joint::FLEXION
                .into_iter()
                .map(|j| (j.to_string(), max(j)))
                .collect(),
            muscles,
            points,
        },
    )
}
