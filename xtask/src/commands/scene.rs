//! `cargo xtask scene`: a model at a posture under muscle loads, as a scene file.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_model::lesion::{Lesion, LesionFile, LesionRecord, apply};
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
    /// Lesions of the network.
    #[command(flatten)]
    pub lesions: LesionArgs,
}

/// Lesions to apply to the model (shared by every command that builds a network).
#[derive(Args, Clone, Default)]
pub struct LesionArgs {
    /// A lesion, repeatable: `rupture:STRUCTURE[@FRACTION]`, `lengthen:STRUCTURE:MM`,
    /// `weaken:STRUCTURE:FACTOR` or `adhere:STRUCTURE:BONE` (a structure, or one string by
    /// name). Applied after the parameter file, after those of --lesions.
    #[arg(long = "lesion", value_name = "SPEC")]
    pub lesion: Vec<String>,
    /// A lesion file (extensor-lesions/1, e.g. experiments/lesions/mallet.json).
    #[arg(long = "lesions", value_name = "FILE")]
    pub lesions: Option<PathBuf>,
}

/// The lesions a command was given, read and parsed.
#[derive(Clone, Default)]
pub struct LesionSet {
    /// Every lesion, those of the file first.
    pub lesions: Vec<Lesion>,
    /// The lesion file, if one was given, and its path.
    pub file: Option<(LesionFile, PathBuf)>,
}

impl LesionArgs {
    /// Reads `--lesions` and parses every `--lesion`; errors name the option.
    pub fn read(&self) -> Result<LesionSet, Box<dyn std::error::Error>> {
        let mut set = LesionSet::default();
        if let Some(path) = &self.lesions {
            let file = LesionFile::read(path).map_err(|e| format!("--lesions: {e}"))?;
            set.lesions.extend(file.lesions.iter().cloned());
            set.file = Some((file, path.clone()));
        }
        for spec in &self.lesion {
            set.lesions
                .push(Lesion::parse(spec).map_err(|e| format!("--lesion {e}"))?);
        }
        Ok(set)
    }
}

impl LesionSet {
    /// Whether there are no lesions.
    pub fn is_empty(&self) -> bool {
        self.lesions.is_empty()
    }

    /// Prints a note when there is an adhesion: a command whose patterns are solved on the
    /// network their muscles reach (`Model::restricted_to`) leaves out an adhered band
    /// that no muscle of the pattern pulls, though the posture can stretch it between the
    /// bone it sticks to and the one it inserts on.
    pub fn note_adhesions(&self, command: &str) {
        if self
            .lesions
            .iter()
            .any(|l| matches!(l, Lesion::Adhere { .. }))
        {
            eprintln!(
                "note: {command} solves each muscle pattern on the network its muscles reach, \
                 which leaves out the passive stretch of an adhered band that none of them \
                 pulls; `cargo xtask lesion` solves an adhered model whole"
            );
        }
    }

    /// The posture adhesions are pinned in: the lesion file's, else `posture` (the
    /// command's), else the model's reference posture.
    pub fn pinned_at(&self, model: &Model, posture: Option<Posture>) -> Posture {
        self.file
            .as_ref()
            .and_then(|(f, _)| f.pinned_at)
            .or(posture)
            .unwrap_or(model.file.reference_posture)
    }

    /// The specs, as results record them.
    pub fn specs(&self) -> Vec<String> {
        self.lesions.iter().map(ToString::to_string).collect()
    }

    /// `model` with the lesions applied (unchanged without lesions), and the record of
    /// what they did; errors name the option.
    pub fn apply(
        &self,
        model: Model,
        posture: Option<Posture>,
    ) -> Result<(Model, Option<LesionRecord>), Box<dyn std::error::Error>> {
        if self.is_empty() {
            return Ok((model, None));
        }
        let at = self.pinned_at(&model, posture);
        let option = if self.file.is_some() {
            "--lesions/--lesion"
        } else {
            "--lesion"
        };
        let lesioned = apply(&model, &self.lesions, at).map_err(|e| format!("{option}: {e}"))?;
        for m in &lesioned.record.detached_muscles {
            eprintln!(
                "note: {option}: muscle {m} is detached (its tendon no longer reaches a bone): \
                 a force asked of it is left out"
            );
        }
        Ok((lesioned.model, Some(lesioned.record)))
    }

    /// `loads` without the muscles the lesions detached, with a note for each.
    pub fn loads(&self, record: Option<&LesionRecord>, loads: Loads) -> Loads {
        let Some(r) = record else {
            return loads;
        };
        loads
            .into_iter()
            .filter(|(m, _)| {
                let detached = r.detached_muscles.contains(m);
                if detached {
                    eprintln!("note: {m}'s force is left out: the lesions detached it");
                }
                !detached
            })
            .collect()
    }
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
    let lesions = n.lesions.read()?;
    let model = load_model_scaled(&n.model, n.params.as_ref(), a.element_scale)?;
    let posture = resolve_posture(&n.posture)?;
    let loads = parse_loads(&model, n.load, n.muscles.as_deref())?;
    let (model, record) = lesions.apply(model, Some(posture))?;
    let loads = lesions.loads(record.as_ref(), loads);
    let scene = assemble(&model, posture, &loads)?;
    // The scene records the lesions its network was made with, as an extra key that
    // `solve` keeps.
    let extra = record
        .map(|r| serde_json::json!({ "lesions": r }))
        .filter(|_| !lesions.is_empty());
    scene.write(&a.out, extra.as_ref())?;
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
