//! `cargo xtask gen-models`: writes data/models/{full,trivial,demo}.json from the anatomy
//! builder (crates/anatomy) on data/skeleton/middle_finger.json; `--check` writes nothing
//! and fails, naming the first difference, when a committed file is not what it builds.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_anatomy::compare::{Json, first_difference};
use extensor_model::network::{Model, ModelFile};

use super::CmdResult;
use crate::paths;

/// Arguments of `cargo xtask gen-models`.
#[derive(Args)]
pub struct GenModelsArgs {
    /// Write nothing; exit non-zero, naming each differing file's first difference (its key
    /// path, the committed value and the built one), if a model file is not what the
    /// builder makes.
    #[arg(long)]
    pub check: bool,
    /// The folder of the model files (default data/models).
    #[arg(long)]
    pub dir: Option<PathBuf>,
}

/// One built model: its file and the text the builder writes there.
struct Built {
    path: PathBuf,
    text: String,
}

/// Builds every model on the repository's skeleton and checks each as a model file would
/// be checked on loading: a model that fails is an error, and nothing is written.
fn build_all(dir: &std::path::Path) -> Result<Vec<Built>, Box<dyn std::error::Error>> {
    // The repository's skeleton, as the binary carries it (paths: built-in data).
    let skeleton = paths::skeleton()?;
    let mut out = Vec::new();
    for name in extensor_anatomy::models::NAMES {
        let file: ModelFile = extensor_anatomy::models::build(name, &skeleton)
            .expect("one of the names it builds")
            .map_err(|e| format!("on {}: {e}", paths::SKELETON_PATH))?;
        Model::from_parts(file.clone(), skeleton.clone()).map_err(|e| {
            format!(
                "the builder's model {name} on {} does not pass the model checks: {e}",
                paths::SKELETON_PATH
            )
        })?;
        out.push(Built {
            path: dir.join(format!("{name}.json")),
            text: extensor_anatomy::models::file_text(&file),
        });
    }
    Ok(out)
}

/// How a file differs from the built text, in words; `None` when it is the same text.
fn difference(committed: Option<&str>, built: &str) -> Option<String> {
    let committed = match committed {
        None => return Some("missing".to_string()),
        Some(text) if text == built => return None,
        Some(text) => text,
    };
    let committed_json = match Json::parse(committed) {
        Ok(j) => j,
        Err(e) => return Some(format!("not valid JSON: {e}")),
    };
    let built_json = Json::parse(built).expect("serde_json writes JSON");
    if let Some(d) = first_difference(&committed_json, &built_json) {
        return Some(d.to_string());
    }
    let line = committed
        .lines()
        .zip(built.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| committed.lines().count().min(built.lines().count()))
        + 1;
    Some(format!(
        "the same values, written differently from line {line} on (key order or layout)"
    ))
}

/// Runs the command.
pub fn run(a: GenModelsArgs) -> CmdResult {
    let dir = a
        .dir
        .clone()
        .unwrap_or_else(|| paths::default_file("data/models"));
    let built = build_all(&dir)?;
    let committed: Vec<Option<String>> = built
        .iter()
        .map(|b| std::fs::read_to_string(&b.path).ok())
        .collect();
    if a.check {
        let mut differ = 0;
        for (b, c) in built.iter().zip(&committed) {
            if let Some(d) = difference(c.as_deref(), &b.text) {
                eprintln!("{}: {d}", paths::shown(&b.path));
                differ += 1;
            }
        }
        if differ > 0 {
            eprintln!(
                "error: {differ} of {} model files are not what crates/anatomy builds; \
                 run `cargo xtask gen-models` to write them (data/models/README.md)",
                built.len()
            );
            return Ok(ExitCode::FAILURE);
        }
        eprintln!(
            "{} model files in {} are what crates/anatomy builds",
            built.len(),
            paths::shown(&dir)
        );
        return Ok(ExitCode::SUCCESS);
    }
    for (b, c) in built.iter().zip(&committed) {
        let what = match difference(c.as_deref(), &b.text) {
            None => "unchanged".to_string(),
            Some(d) => format!("changed: {d}"),
        };
        extensor_model::files::write_atomically(&b.path, b.text.as_bytes())?;
        eprintln!("wrote {} ({what})", paths::shown(&b.path));
    }
    Ok(ExitCode::SUCCESS)
}
