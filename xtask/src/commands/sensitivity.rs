//! `cargo xtask sensitivity`: exact derivatives of an equilibrium's read-outs with respect
//! to the model's parameters (see `extensor_model::sensitivity`).
//!
//! Writes DIR/sensitivity/MODEL_POSTURE.parquet, one row per (output, parameter): output,
//! output_value, parameter, parameter_value, derivative (output unit per parameter unit) and
//! elasticity d ln y / d ln p; DIR/sensitivity/MODEL_POSTURE.json (the solve, the kinks, the
//! largest elasticities first, among outputs not near zero: see [`ranking_floor`]) and the
//! heat map DIR/figures/sensitivity_MODEL_POSTURE.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::network::{Model, assemble};
use extensor_model::scene::Scene;
use extensor_model::sensitivity::{Derivative, Kink, Parameter, structure_strain};
use extensor_model::{Equilibrium, SceneSolver, SolverOptions};
use serde::Serialize;
use serde_json::json;

use super::CmdResult;
use super::scene::{NetworkArgs, load_model, parse_loads, resolve_posture};
use crate::figures;
use crate::provenance::{Provenance, write_summary};
use crate::tables::Table;

/// Arguments of `cargo xtask sensitivity`.
#[derive(Args, Clone)]
pub struct SensitivityArgs {
    /// The network.
    #[command(flatten)]
    pub network: NetworkArgs,
    /// Parameters, comma-separated: E.structure.NAME, E.string.NAME, L.structure.NAME,
    /// L.string.NAME, F.MUSCLE, r.pulley.NAME, r.obstacle.NAME (default: E and L of every
    /// band, tendon, fibre and ligament, F of every muscle that pulls, r of every pulley).
    #[arg(long)]
    pub wrt: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// Structures left out of the default parameter list: the restraints, which are guides to
/// anchors 4 m away in these models (a modelling device: their rest length's elasticity
/// measures the 4 m, not the anatomy; see data/models/README.md), and the flexors, unloaded
/// in the study.
const NOT_DEFAULT: [&str; 6] = [
    "sagittal_band",
    "midline_restraint",
    "flexor_sheath",
    "transverse_retinacular_ligament",
    "fds",
    "fdp",
];

/// The fibre bundles whose mean force is an output.
const BUNDLES: [&str; 4] = [
    "ulnar_interosseous_medial_fibers",
    "radial_interosseous_medial_fibers",
    "ulnar_extensor_lateral_fibers",
    "radial_extensor_lateral_fibers",
];

/// The structures whose strain is an output (the identification's).
const STRAINS: [&str; 3] = [
    "extensor_medial_band",
    "ulnar_lateral_band",
    "terminal_tendon",
];

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Output name.
    pub output: String,
    /// Its value at the equilibrium.
    pub output_value: f64,
    /// Parameter name.
    pub parameter: String,
    /// Its value.
    pub parameter_value: f64,
    /// d output / d parameter.
    pub derivative: f64,
    /// d ln output / d ln parameter (NaN where the output or the parameter is 0).
    pub elasticity: f64,
}

/// Outputs smaller than this are left out of the ranking of the largest elasticities (they
/// stay in the table): a nearly slack bundle's elasticity is huge for a tiny derivative.
/// 0.05 N for forces, 0.5 N·mm for torques, 1e-4 for strains.
pub fn ranking_floor(output: &str) -> f64 {
    if output.starts_with("strain_") {
        1e-4
    } else if output.ends_with("_nmm") {
        0.5
    } else {
        0.05
    }
}

/// The default parameters of `model` under `scene`'s loads.
pub fn default_parameters(model: &Model, scene: &Scene) -> Vec<Parameter> {
    let mut structures: Vec<String> = Vec::new();
    for s in &model.file.strings {
        if !NOT_DEFAULT.contains(&s.structure.as_str()) && !structures.contains(&s.structure) {
            structures.push(s.structure.clone());
        }
    }
    let mut out: Vec<Parameter> = structures
        .iter()
        .map(|s| Parameter::StructureModulus(s.clone()))
        .collect();
    out.extend(
        structures
            .iter()
            .map(|s| Parameter::StructureRestLength(s.clone())),
    );
    out.extend(
        scene
            .loads
            .iter()
            .filter(|l| l.force > 0.0)
            .map(|l| Parameter::MuscleForce(l.muscle.clone())),
    );
    out.extend(
        model
            .skeleton
            .pulleys
            .iter()
            .map(|p| Parameter::PulleyRadius(p.name.clone())),
    );
    out
}

/// The outputs: name, value at the equilibrium, and derivative along `d` (if given).
fn outputs(
    scene: &Scene,
    eq: &Equilibrium,
    d: Option<&Derivative>,
    fibers: &[extensor_montecarlo::Fiber],
) -> Vec<(String, f64, f64)> {
    let r = &eq.readout;
    let mut out = Vec::new();
    for (name, s) in [
        ("medial_tendon_n", "medial_tendon"),
        ("terminal_tendon_n", "terminal_tendon"),
    ] {
        let f = r
            .structure_attachment_forces
            .get(s)
            .copied()
            .unwrap_or_default();
        let df = d
            .and_then(|d| d.structure_attachment_forces.get(s).copied())
            .unwrap_or_default();
        let n = f.norm();
        out.push((
            name.to_string(),
            n,
            if n > 0.0 { f.dot(&df) / n } else { 0.0 },
        ));
    }
    for (j, t) in &r.joint_torques {
        out.push((
            format!("{j}_torque_nmm"),
            *t,
            d.map_or(0.0, |d| d.joint_torques[j]),
        ));
    }
    if let Some(tip) = &r.fingertip {
        let dtip = d.and_then(|d| d.fingertip_force);
        out.push((
            "tip_sagittal_x_n".into(),
            tip.sagittal[0],
            dtip.map_or(0.0, |t| t.1[0]),
        ));
        out.push((
            "tip_sagittal_y_n".into(),
            tip.sagittal[1],
            dtip.map_or(0.0, |t| t.1[1]),
        ));
    }
    for s in STRAINS {
        if let Some(v) = structure_strain(scene, &r.strains, s) {
            let dv = d
                .and_then(|d| d.structure_strain(scene, &r.strains, s))
                .unwrap_or(0.0);
            out.push((format!("strain_{s}"), v, dv));
        }
    }
    for b in BUNDLES {
        let mine: Vec<&extensor_montecarlo::Fiber> =
            fibers.iter().filter(|f| f.bundle == b).collect();
        if mine.is_empty() {
            continue;
        }
        let mean = |t: &[f64]| {
            mine.iter()
                .map(|f| f.elements.iter().map(|&e| t[e]).sum::<f64>() / f.elements.len() as f64)
                .sum::<f64>()
                / mine.len() as f64
        };
        out.push((
            format!("{b}_mean_n"),
            mean(&r.tensions),
            d.map_or(0.0, |d| mean(&d.tensions)),
        ));
    }
    out
}

/// Runs the command.
pub fn run(a: SensitivityArgs) -> CmdResult {
    let o = execute(&a)?;
    println!("largest elasticities (d ln output / d ln parameter):");
    for r in o.largest.iter().take(15) {
        println!(
            "  {:>8.3}  {:<42} wrt {}",
            r.elasticity, r.output, r.parameter
        );
    }
    if !o.undefined.is_empty() {
        eprintln!("no derivative for: {}", o.undefined.join("; "));
    }
    if !o.kinks.is_empty() {
        eprintln!(
            "{} element(s) or contact(s) at a kink (one-sided derivatives): {}",
            o.kinks.len(),
            o.kinks.join("; ")
        );
    }
    eprintln!("{}", o.line);
    Ok(ExitCode::SUCCESS)
}

/// What a run hands to its caller.
pub struct Outcome {
    /// The rows with a finite elasticity, largest |elasticity| first.
    pub largest: Vec<Row>,
    /// Parameters without a derivative, and why.
    pub undefined: Vec<String>,
    /// Elements and contacts at a kink.
    pub kinks: Vec<String>,
    /// One summary line.
    pub line: String,
    /// Time of the derivatives (ms).
    pub derivative_ms: f64,
}

/// Computes and writes the sensitivities of `a`.
pub fn execute(a: &SensitivityArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let n = &a.network;
    let model = load_model(&n.model, n.params.as_ref())?;
    let posture = resolve_posture(&n.posture)?;
    let loads = parse_loads(&model, n.load, n.muscles.as_deref())?;
    let scene = assemble(&model, posture, &loads)?;
    let opts = SolverOptions::default();
    let mut solver = SceneSolver::new(&scene);
    let eq = solver.solve(&scene, None, &opts)?;
    let params: Vec<Parameter> = match &a.wrt {
        Some(list) => list
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| s.trim().parse::<Parameter>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("--wrt: {e}"))?,
        None => default_parameters(&model, &scene),
    };
    let mut directions = Vec::with_capacity(params.len());
    let mut values = Vec::with_capacity(params.len());
    for p in &params {
        directions.push(
            p.direction(&model, &scene)
                .map_err(|e| format!("--wrt {p}: {e}"))?,
        );
        values.push(p.value(&model, &scene)?);
    }
    // Timed on a second evaluation (the first one pays for page faults and caches).
    let _ = solver.sensitivities(&scene, &eq, &directions, &opts);
    let t = Instant::now();
    let sens = solver.sensitivities(&scene, &eq, &directions, &opts);
    let derivative_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let warm = solver.solve(&scene, Some(&eq.positions), &opts)?;
    let _ = warm;
    let resolve_ms = t.elapsed().as_secs_f64() * 1e3;
    let (derivatives, kinks, undefined): (Vec<Option<Derivative>>, Vec<Kink>, Vec<String>) =
        match sens {
            Ok(s) => (
                s.derivatives.into_iter().map(Some).collect(),
                s.kinks,
                Vec::new(),
            ),
            Err(_) => {
                // One parameter has no derivative (a muscle on a slack string): find which.
                let mut ds = Vec::new();
                let mut bad = Vec::new();
                let mut kinks = Vec::new();
                for (p, d) in params.iter().zip(&directions) {
                    match solver.sensitivities(&scene, &eq, std::slice::from_ref(d), &opts) {
                        Ok(mut s) => {
                            kinks = s.kinks;
                            ds.push(s.derivatives.pop());
                        }
                        Err(e) => {
                            bad.push(format!("{p}: {e}"));
                            ds.push(None);
                        }
                    }
                }
                (ds, kinks, bad)
            }
        };
    let fibers = extensor_montecarlo::find_fibers(
        &scene,
        &BUNDLES
            .iter()
            .filter(|b| scene.elements.iter().any(|e| &e.structure == *b))
            .map(|b| b.to_string())
            .collect::<Vec<_>>(),
    )
    .unwrap_or_default();
    let base = outputs(&scene, &eq, None, &fibers);
    let mut rows = Vec::new();
    for ((p, v), d) in params.iter().zip(&values).zip(&derivatives) {
        let outs = d.as_ref().map(|d| outputs(&scene, &eq, Some(d), &fibers));
        for (k, (name, y, _)) in base.iter().enumerate() {
            let dy = outs.as_ref().map_or(f64::NAN, |o| o[k].2);
            let elasticity = if *y != 0.0 && *v != 0.0 {
                dy * v / y
            } else {
                f64::NAN
            };
            rows.push(Row {
                output: name.clone(),
                output_value: *y,
                parameter: p.to_string(),
                parameter_value: *v,
                derivative: dy,
                elasticity,
            });
        }
    }
    let stem = format!("{}_{}", model.file.name, n.posture.replace(',', "_"));
    let dir = a.out.join("sensitivity");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    Table::of(&rows)
        .str("output", |r| r.output.clone())
        .f64("output_value", |r| r.output_value)
        .str("parameter", |r| r.parameter.clone())
        .f64("parameter_value", |r| r.parameter_value)
        .f64("derivative", |r| r.derivative)
        .f64("elasticity", |r| r.elasticity)
        .write_parquet(&dir.join(format!("{stem}.parquet")))?;
    let mut ranked: Vec<&Row> = rows
        .iter()
        .filter(|r| r.elasticity.is_finite() && r.output_value.abs() >= ranking_floor(&r.output))
        .collect();
    ranked.sort_by(|a, b| b.elasticity.abs().total_cmp(&a.elasticity.abs()));
    let kink_names: Vec<String> = kinks
        .iter()
        .map(|k| match k {
            Kink::Element { index, stretch } => format!(
                "element {index} ({}) at its rest length (stretch {stretch:.2e} mm)",
                scene.elements[*index].string.as_deref().unwrap_or("?")
            ),
            Kink::Contact { index, depth } => {
                let [node, o] = scene.contacts[*index];
                format!(
                    "node {} exactly on {} (depth {depth:.2e} mm)",
                    scene.nodes[node].name, scene.obstacles[o].name
                )
            }
        })
        .collect();
    write_summary(
        &dir.join(format!("{stem}.json")),
        &json!({
            "schema": "extensor-sensitivity/1",
            "model": crate::paths::shown(std::path::Path::new(&model.source)),
            "posture": posture,
            "loads_n": loads,
            "solve": {"iterations": eq.minimum.iterations, "max_residual_n": eq.minimum.max_residual, "stable": eq.minimum.stable},
            "parameters": params.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
            "undefined": undefined,
            "kinks": kink_names,
            "derivative_ms": derivative_ms,
            "resolve_at_equilibrium_ms": resolve_ms,
            "largest": ranked.iter().take(30).collect::<Vec<_>>(),
            "provenance": Provenance::now(),
        }),
    )?;
    let outputs_names: Vec<String> = base.iter().map(|b| b.0.clone()).collect();
    let param_names: Vec<String> = params.iter().map(|p| p.to_string()).collect();
    let values: Vec<Vec<f64>> = outputs_names
        .iter()
        .map(|o| {
            param_names
                .iter()
                .map(|p| {
                    rows.iter()
                        .find(|r| &r.output == o && &r.parameter == p)
                        .map_or(f64::NAN, |r| r.elasticity)
                })
                .collect()
        })
        .collect();
    let figdir = a.out.join("figures");
    std::fs::create_dir_all(&figdir).map_err(|e| format!("{}: {e}", figdir.display()))?;
    figures::sensitivity::draw(
        &figdir.join(format!("sensitivity_{stem}")),
        &figures::sensitivity::Heatmap {
            title: format!(
                "Elasticities d ln y / d ln p: {} model, {}",
                model.file.name, n.posture
            ),
            outputs: outputs_names,
            parameters: param_names,
            values,
        },
    )?;
    let line = format!(
        "sensitivity: {} parameters x {} outputs in {:.2} ms (a warm solve from the equilibrium itself: {:.2} ms; the cold solve took {} iterations); {:.2} s in all; wrote {}",
        params.len(),
        base.len(),
        derivative_ms,
        resolve_ms,
        eq.minimum.iterations,
        start.elapsed().as_secs_f64(),
        dir.join(format!("{stem}.parquet")).display()
    );
    Ok(Outcome {
        largest: ranked.into_iter().cloned().collect(),
        undefined,
        kinks: kink_names,
        line,
        derivative_ms,
    })
}
