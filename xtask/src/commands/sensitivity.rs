//! `cargo xtask sensitivity`: exact derivatives of an equilibrium's read-outs with respect
//! to the model's parameters (see `extensor_model::sensitivity`).
//!
//! Writes DIR/sensitivity/MODEL_POSTURE.parquet, one row per (output, parameter): output,
//! output_value, parameter, parameter_value, derivative (output unit per parameter unit) and
//! elasticity d ln y / d ln p; DIR/sensitivity/MODEL_POSTURE.json (the solve, the kinks, the
//! largest elasticities first, among outputs not near zero: see
//! `extensor_study::sensitivity::Output::ranking_floor`) and the
//! heat map DIR/figures/sensitivity_MODEL_POSTURE.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::SolverOptions;
use extensor_model::sensitivity::Parameter;
use extensor_study::files::write_result;
use extensor_study::sensitivity::{Row, SensitivityInputs, sensitivity};

use super::CmdResult;
use super::scene::{NetworkArgs, load_model, parse_loads, resolve_posture};
use crate::provenance;
use crate::tables::Table;
use extensor_figures::figures;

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

/// Runs the command.
pub fn run(a: SensitivityArgs) -> CmdResult {
    let o = execute(&a)?;
    println!("largest elasticities (d ln output / d ln parameter):");
    for r in o.largest.iter().take(15) {
        println!(
            "  {:>8.3}  {:<42} wrt {}",
            r.elasticity,
            r.output.to_string(),
            r.parameter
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

/// The parameters of `--wrt`, or `None` for the default ones.
fn parse_wrt(wrt: Option<&str>) -> Result<Option<Vec<Parameter>>, String> {
    wrt.map(|list| {
        list.split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| s.trim().parse::<Parameter>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("--wrt: {e}"))
    })
    .transpose()
}

/// Computes and writes the sensitivities of `a`.
pub fn execute(a: &SensitivityArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let n = &a.network;
    let lesions = n.lesions.read()?;
    let model = load_model(&n.model, n.params.as_ref())?;
    let posture = resolve_posture(&n.posture)?;
    let loads = parse_loads(&model, n.load, n.muscles.as_deref())?;
    let (model, record) = lesions.apply(model, Some(posture))?;
    let loads = lesions.loads(record.as_ref(), loads);
    let s = sensitivity(&SensitivityInputs {
        model: &model,
        posture,
        loads: &loads,
        parameters: parse_wrt(a.wrt.as_deref())?,
        options: SolverOptions::default(),
    })
    .map_err(|e| match e {
        extensor_study::sensitivity::SensitivityError::Parameter { parameter, message } => {
            format!("--wrt {parameter}: {message}")
        }
        e => e.to_string(),
    })?;
    let stem = format!("{}_{}", model.file.name, n.posture.replace(',', "_"));
    let dir = a.out.join("sensitivity");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    write_rows(&s.rows, &dir.join(format!("{stem}.parquet")))?;
    let summary = s.summary(
        crate::paths::shown(Path::new(&model.source)),
        posture,
        loads,
        provenance::with_lesions(&lesions),
    );
    write_result(&dir.join(format!("{stem}.json")), &summary)?;
    let figdir = a.out.join("figures");
    std::fs::create_dir_all(&figdir).map_err(|e| format!("{}: {e}", figdir.display()))?;
    figures::sensitivity::draw(
        &figdir.join(format!("sensitivity_{stem}")),
        &figures::sensitivity::Heatmap {
            title: format!(
                "Elasticities d ln y / d ln p: {} model, {}",
                model.file.name, n.posture
            ),
            outputs: s.outputs.iter().map(|(o, _)| o.to_string()).collect(),
            parameters: s.parameters.iter().map(|p| p.to_string()).collect(),
            values: s.elasticities(),
        },
    )?;
    let line = format!(
        "sensitivity: {} parameters x {} outputs in {:.2} ms (a warm solve from the equilibrium itself: {:.2} ms; the cold solve took {} iterations); {:.2} s in all; wrote {}",
        s.parameters.len(),
        s.outputs.len(),
        s.derivative_ms,
        s.resolve_at_equilibrium_ms,
        s.solve.iterations,
        start.elapsed().as_secs_f64(),
        dir.join(format!("{stem}.parquet")).display()
    );
    Ok(Outcome {
        largest: s.largest().into_iter().cloned().collect(),
        undefined: s.undefined,
        kinks: s.kinks,
        line,
        derivative_ms: s.derivative_ms,
    })
}

fn write_rows(rows: &[Row], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    Table::of(rows)
        .str("output", |r| r.output.to_string())
        .f64("output_value", |r| r.output_value)
        .str("parameter", |r| r.parameter.to_string())
        .f64("parameter_value", |r| r.parameter_value)
        .f64("derivative", |r| r.derivative)
        .f64("elasticity", |r| r.elasticity)
        .write_parquet(path)
}
