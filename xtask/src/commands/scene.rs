//! `cargo xtask scene`: a model at a posture under muscle loads, as a scene file.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_model::network::{Loads, Model, Params, assemble};
use extensor_model::skeleton::Posture;

use super::CmdResult;
use crate::paths;

/// The network to build: model, posture, loads and parameters (shared by the commands that
/// assemble a scene).
#[derive(Args, Clone)]
pub struct NetworkArgs {
    /// Model name (data/models/NAME.json) or path to a model file.
    #[arg(long)]
    pub model: String,
    /// Posture name (extension, mid-flexion, flexion), or MCP,PIP,DIP or MCP,PIP,DIP,ABD in
    /// degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub posture: String,
    /// Puts EDC, UI, RI and LU at this force (N).
    #[arg(long, allow_negative_numbers = true)]
    pub load: Option<f64>,
    /// Muscle forces, e.g. EDC=2.9,UI=0 (N); these override --load.
    #[arg(long)]
    pub muscles: Option<String>,
    /// Parameter overrides (extensor-params/1).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

/// Arguments of `cargo xtask scene`.
#[derive(Args)]
pub struct SceneArgs {
    /// The network.
    #[command(flatten)]
    pub network: NetworkArgs,
    /// Where to write the scene.
    #[arg(long)]
    pub out: PathBuf,
    /// Divides the strings into elements this many times as long as the model file says
    /// (coarser above 1, finer below; before any parameter file is applied).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub element_scale: f64,
}

/// The muscles `--load N` sets.
pub const STUDY_MUSCLES: [&str; 4] = ["EDC", "UI", "RI", "LU"];

/// Parses `--load` and `--muscles` into muscle forces for `model`. `--load` sets those of
/// EDC, UI, RI and LU that the model has.
pub fn parse_loads(
    model: &Model,
    load: Option<f64>,
    muscles: Option<&str>,
) -> Result<Loads, String> {
    let mut loads = Loads::new();
    if let Some(n) = load {
        if !(n.is_finite() && n >= 0.0) {
            return Err(format!("--load {n}: must be a finite force >= 0 N"));
        }
        for m in STUDY_MUSCLES {
            if model.file.muscles.iter().any(|x| x.name == m) {
                loads.insert(m.to_string(), n);
            } else {
                eprintln!("note: --load: the model has no muscle {m}");
            }
        }
    }
    if let Some(spec) = muscles {
        for item in spec.split(',').filter(|s| !s.trim().is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| format!("--muscles {item:?}: expected NAME=FORCE"))?;
            let f: f64 = value
                .trim()
                .parse()
                .map_err(|e| format!("--muscles {item:?}: {e}"))?;
            if !(f.is_finite() && f >= 0.0) {
                return Err(format!(
                    "--muscles {item:?}: force must be finite and >= 0 N"
                ));
            }
            loads.insert(name.trim().to_string(), f);
        }
    }
    Ok(loads)
}

/// Resolves a posture name or angle list.
pub fn resolve_posture(text: &str) -> Result<Posture, Box<dyn std::error::Error>> {
    if text.contains(',') {
        return Ok(Posture::parse_angles(text)?);
    }
    Ok(paths::postures()?.resolve(text)?)
}

/// Loads a model and applies a parameter file.
pub fn load_model(
    name: &str,
    params: Option<&PathBuf>,
) -> Result<Model, Box<dyn std::error::Error>> {
    load_model_scaled(name, params, 1.0)
}

/// Loads a model, divides its strings into elements `element_scale` times as long
/// ([`Model::with_element_lengths_scaled`]), and applies a parameter file.
pub fn load_model_scaled(
    name: &str,
    params: Option<&PathBuf>,
    element_scale: f64,
) -> Result<Model, Box<dyn std::error::Error>> {
    let mut model = paths::model(name).load()?;
    if element_scale != 1.0 {
        model = model
            .with_element_lengths_scaled(element_scale)
            .map_err(|e| format!("--element-scale {element_scale}: {e}"))?;
    }
    Ok(match params {
        Some(p) => Params::read(p)?.apply(&model, &p.display().to_string())?,
        None => model,
    })
}

/// Runs the command.
pub fn run(a: SceneArgs) -> CmdResult {
    let n = &a.network;
    let model = load_model_scaled(&n.model, n.params.as_ref(), a.element_scale)?;
    let posture = resolve_posture(&n.posture)?;
    let loads = parse_loads(&model, n.load, n.muscles.as_deref())?;
    let scene = assemble(&model, posture, &loads)?;
    scene.write(&a.out, None)?;
    eprintln!(
        "wrote {}: {} nodes ({} free), {} elements, {} contact pairs",
        a.out.display(),
        scene.nodes.len(),
        scene.nodes.iter().filter(|n| !n.fixed).count(),
        scene.elements.len(),
        scene.contacts.len()
    );
    Ok(ExitCode::SUCCESS)
}
