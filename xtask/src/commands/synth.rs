//! `cargo xtask synth-strains`: the synthetic strain target, made by the model itself from
//! known ("truth") parameters (see data/strains/README.md).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_identify::synth::{Protocol, synthesize};
use extensor_model::SolverOptions;
use extensor_model::network::Params;
use serde::Deserialize;

use super::CmdResult;
use super::scene::resolve_posture;
use crate::paths;
use crate::provenance;

/// Arguments of `cargo xtask synth-strains`.
#[derive(Args)]
pub struct SynthArgs {
    /// The protocol (default experiments/synthetic_strains.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// The truth parameter file (default: the experiment's).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Where to write the CSV (default: the experiment's, data/strains/synthetic.csv).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the noise (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Standard deviation of Gaussian noise added to every strain (default: the experiment's).
    #[arg(long)]
    pub noise: Option<f64>,
}

/// The protocol file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SynthExperiment {
    schema: String,
    name: String,
    #[serde(default)]
    #[allow(dead_code)]
    description: String,
    model: String,
    truth: String,
    out: String,
    seed: u64,
    noise_sd: f64,
    postures: Vec<String>,
    patterns: BTreeMap<String, Vec<String>>,
    loads_n: Vec<f64>,
    structures: Vec<String>,
}

/// Runs the command.
pub fn run(a: SynthArgs) -> CmdResult {
    let exp_path = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/synthetic_strains.json"));
    let exp: SynthExperiment =
        extensor_study::files::read_experiment(&exp_path, |e: &SynthExperiment| &e.schema)?;
    let truth_path = a
        .truth
        .clone()
        .unwrap_or_else(|| paths::beside(&exp_path, &exp.truth));
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| paths::beside(&exp_path, &exp.out));
    let seed = a.seed.unwrap_or(exp.seed);
    let noise = a.noise.unwrap_or(exp.noise_sd);
    if !(noise.is_finite() && (0.0..0.5).contains(&noise)) {
        return Err(
            format!("--noise {noise}: must be a standard deviation of strain in [0, 0.5)").into(),
        );
    }
    let model_path = paths::model_in(&exp_path, "model", &exp.model)?;
    let model = model_path.load()?;
    let truth = Params::read(&truth_path)?.apply(&model, &truth_path.display().to_string())?;
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    let protocol = Protocol {
        postures,
        patterns: exp
            .patterns
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
        loads_n: exp.loads_n.clone(),
        structures: exp.structures.clone(),
    };
    let truth_file = provenance::input_file("truth", &truth_path)?;
    let comments = vec![
        format!(
            "source: synthetic strains made by the model itself ({}), not cadaver measurements",
            exp.name
        ),
        format!(
            "model: data/models/{}.json (sha256 {})",
            exp.model,
            model_path.input("model")?.sha256
        ),
        format!("truth: {} (sha256 {})", exp.truth, truth_file.sha256),
        "protocol: experiments/synthetic_strains.json".to_string(),
        format!("seed: {seed}"),
        format!("noise_sd: {noise}"),
        "regenerate: cargo xtask synth-strains".to_string(),
        "strain of a structure: total stretch of its elements over their total rest length"
            .to_string(),
    ];
    let data = synthesize(
        &truth,
        &protocol,
        noise,
        seed,
        &SolverOptions::default(),
        comments,
    )?;
    let muscles: Vec<&str> = model.file.muscles.iter().map(|m| m.name.as_str()).collect();
    extensor_model::files::write_atomically(&out, data.to_csv(&muscles).as_bytes())?;
    eprintln!(
        "wrote {}: {} rows, {} conditions (synthetic, seed {seed}, noise SD {noise})",
        out.display(),
        data.rows.len(),
        data.conditions.len()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unknown key in the protocol is rejected, naming the file and the key.
    #[test]
    fn an_unknown_key_in_the_protocol_is_named() {
        let file = paths::checkout().join("experiments/synthetic_strains.json");
        let text = paths::read_text(&file).unwrap();
        let at = text.find('{').unwrap() + 1;
        let dir = std::env::temp_dir().join(format!("xtask-synth-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("synthetic_strains.json");
        std::fs::write(
            &bad,
            format!("{}\"bogus_key\": 1,{}", &text[..at], &text[at..]),
        )
        .unwrap();
        extensor_study::files::read_experiment(&file, |e: &SynthExperiment| &e.schema).unwrap();
        let e = extensor_study::files::read_experiment(&bad, |e: &SynthExperiment| &e.schema)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("synthetic_strains.json") && e.contains("bogus_key"),
            "{e}"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
