//! `cargo xtask merge`: joins the parts of a sharded Monte Carlo (`montecarlo --shard K/N`)
//! into exactly what one unsharded run writes.
//!
//! Every part must come from the same experiment, seed, number of sets, base parameters,
//! input files and code revision (their summary.json says so), and the parts must be shards
//! 1..N of one N, each once: otherwise it is an error naming what differs or which shards
//! are missing or given twice. The rows of every table are put back in set order, and the
//! folder is written by the same code as an unsharded run, so its tables are byte for byte
//! the same (tested).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use extensor_model::SolverOptions;
use extensor_model::network::Params;
use extensor_model::scene::Scene;
use extensor_montecarlo::{
    BundleMean, CaseFailure, CaseStats, FiberForce, MonteCarloExperiment, Perturbed, Quantity,
    SetResult, Study,
};
use serde_json::{Value, json};

use super::CmdResult;
use super::scene::resolve_posture;
use crate::paths;
use crate::provenance::{InputFile, Provenance, write_summary};
use crate::stage::{Shard, StageDir};
use crate::tables::ReadTable;

/// Arguments of `cargo xtask merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The shard folders (montecarlo-shard-K-of-N), or folders holding them.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output folder: writes DIR/montecarlo.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// The shard folders named by `parts` (a folder holding shard folders stands for them).
fn shard_dirs(parts: &[PathBuf]) -> Res<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in parts {
        if p.join("summary.json").exists() {
            out.push(p.clone());
            continue;
        }
        let mut found: Vec<PathBuf> = std::fs::read_dir(p)
            .map_err(|e| format!("{}: {e}", p.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|d| {
                d.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("montecarlo-shard-"))
                    && d.join("summary.json").exists()
            })
            .collect();
        if found.is_empty() {
            return Err(format!("{}: neither a shard folder (no summary.json) nor a folder of montecarlo-shard-K-of-N folders", p.display()).into());
        }
        found.sort();
        out.extend(found);
    }
    Ok(out)
}

/// Runs the command.
pub fn run(a: MergeArgs) -> CmdResult {
    let dirs = shard_dirs(&a.parts)?;
    let mut manifests = Vec::new();
    for d in &dirs {
        let text = paths::read_text(&d.join("summary.json"))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}: {e}", d.join("summary.json").display()))?;
        if v["schema"] != "extensor-montecarlo/1" {
            return Err(format!(
                "{}: not a Monte Carlo result (schema {})",
                d.display(),
                v["schema"]
            )
            .into());
        }
        manifests.push(v);
    }
    let first = &manifests[0];
    for (d, m) in dirs.iter().zip(&manifests).skip(1) {
        for key in [
            "experiment",
            "seed",
            "sets",
            "base_params",
            "geometry",
            "inputs",
            "revision",
        ] {
            if m[key] != first[key] {
                return Err(format!(
                    "{}: its {key} differs from that of {}: parts of different runs cannot be merged",
                    d.display(),
                    dirs[0].display()
                )
                .into());
            }
        }
    }
    let shards: Vec<Shard> = manifests
        .iter()
        .map(|m| serde_json::from_value(m["shard"].clone()))
        .collect::<Result<_, _>>()?;
    let n = shards[0].count;
    if let Some((d, s)) = dirs.iter().zip(&shards).find(|(_, s)| s.count != n) {
        return Err(format!(
            "{}: shard {}/{} of another split than {}/{n}",
            d.display(),
            s.index,
            s.count,
            shards[0].index
        )
        .into());
    }
    let mut seen: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for (d, s) in dirs.iter().zip(&shards) {
        if let Some(prev) = seen.insert(s.index, d) {
            return Err(format!(
                "shard {}/{n} is given twice: {} and {}",
                s.index,
                prev.display(),
                d.display()
            )
            .into());
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !seen.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!("missing shard(s) {} of {n}", missing.join(", ")).into());
    }
    let mut results: Vec<SetResult> = Vec::new();
    for d in &dirs {
        results.extend(read_part(d)?);
    }
    results.sort_by_key(|r| r.set_id);
    // The study again (its nominal solves give the summary's nominal figures).
    let exp: MonteCarloExperiment = serde_json::from_value(first["experiment"].clone())?;
    let base: Params = serde_json::from_value(first["base_params"].clone())?;
    let model_path = paths::model(&exp.model);
    let model = model_path.load()?;
    let files: Vec<InputFile> = serde_json::from_value(first["inputs"].clone())?;
    // The merge solves the nominal model again: the files it reads for that (the model, its
    // skeleton, the postures) must be those the shards read.
    for now in super::montecarlo::model_inputs(&model_path, &model)? {
        if let Some(f) = files.iter().find(|f| f.role == now.role)
            && now.sha256 != f.sha256
        {
            return Err(format!(
                "{}: the {} file changed since the shards ran",
                now.path, now.role
            )
            .into());
        }
    }
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    let (geometry, _) = super::montecarlo::geometry_of(&model);
    let study = Study::new(
        model,
        base,
        exp,
        postures,
        SolverOptions::default(),
        geometry,
    )?;
    let dir = a.out.join("montecarlo");
    let stage = StageDir::begin(&dir)?;
    let summary =
        super::montecarlo::write_tables(&study, &results, &files, Shard::ALL, stage.path())?;
    write_summary(
        &stage.path().join("run.json"),
        &json!({"provenance": Provenance::now(), "merged_from": dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>()}),
    )?;
    stage.commit()?;
    eprintln!(
        "merge: {} shards, {} sets, {} solves ({} failed); wrote {}",
        n,
        results.len(),
        summary["solver"]["solves"],
        summary["solver"]["failures"],
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// A shard's sets, read back from its tables, summary and failed scenes.
fn read_part(d: &Path) -> Res<Vec<SetResult>> {
    let summary: Value = serde_json::from_str(&paths::read_text(&d.join("summary.json"))?)?;
    let ids: Vec<usize> = serde_json::from_value(summary["set_ids"].clone())?;
    let mut by_id: BTreeMap<usize, SetResult> = ids
        .iter()
        .map(|&k| {
            (
                k,
                SetResult {
                    set_id: k,
                    perturbed: Vec::new(),
                    fibers: Vec::new(),
                    bundles: Vec::new(),
                    stats: Vec::new(),
                    failures: Vec::new(),
                },
            )
        })
        .collect();
    fn get<'a>(
        by_id: &'a mut BTreeMap<usize, SetResult>,
        d: &Path,
        k: usize,
    ) -> Res<&'a mut SetResult> {
        Ok(by_id.get_mut(&k).ok_or_else(|| {
            format!(
                "{}: a row of set {k}, which the shard's summary does not list",
                d.display()
            )
        })?)
    }
    let t = ReadTable::read(&d.join("fiber_forces.parquet"))?;
    let (set, posture, load, structure, fiber, force) = (
        t.f64s("set_id")?,
        t.strings("posture")?,
        t.f64s("load_n")?,
        t.strings("structure")?,
        t.f64s("fiber")?,
        t.f64s("force_n")?,
    );
    for i in 0..t.height() {
        get(&mut by_id, d, set[i] as usize)?
            .fibers
            .push(FiberForce {
                set_id: set[i] as usize,
                posture: posture[i].clone(),
                load_n: load[i],
                structure: structure[i].clone(),
                fiber: fiber[i] as u32,
                force_n: force[i],
            });
    }
    let t = ReadTable::read(&d.join("bundle_means.parquet"))?;
    let (set, posture, load, bundle, mean) = (
        t.f64s("set_id")?,
        t.strings("posture")?,
        t.f64s("load_n")?,
        t.strings("bundle")?,
        t.f64s("mean_force_n")?,
    );
    for i in 0..t.height() {
        get(&mut by_id, d, set[i] as usize)?
            .bundles
            .push(BundleMean {
                set_id: set[i] as usize,
                posture: posture[i].clone(),
                load_n: load[i],
                bundle: bundle[i].clone(),
                mean_force_n: mean[i],
            });
    }
    let t = ReadTable::read(&d.join("sets.parquet"))?;
    let (set, quantity, nominal, delta) = (
        t.f64s("set_id")?,
        t.strings("quantity")?,
        t.f64s("nominal")?,
        t.f64s("delta")?,
    );
    for i in 0..t.height() {
        let q = Quantity::from_name(&quantity[i]).ok_or_else(|| {
            format!(
                "{}: sets.parquet row {i}: unknown quantity {:?}",
                d.display(),
                quantity[i]
            )
        })?;
        get(&mut by_id, d, set[i] as usize)?
            .perturbed
            .push(Perturbed {
                quantity: q,
                nominal: nominal[i],
                delta: delta[i],
            });
    }
    let t = ReadTable::read(&d.join("solves.parquet"))?;
    let (set, posture, load, its, res, stable, start, undetermined) = (
        t.f64s("set_id")?,
        t.strings("posture")?,
        t.f64s("load_n")?,
        t.f64s("iterations")?,
        t.f64s("max_residual_n")?,
        t.strings("stable")?,
        t.strings("start")?,
        t.f64s("undetermined_nodes")?,
    );
    for i in 0..t.height() {
        get(&mut by_id, d, set[i] as usize)?.stats.push(CaseStats {
            set_id: Some(set[i] as usize),
            posture: posture[i].clone(),
            load_n: load[i],
            iterations: its[i] as usize,
            max_residual_n: res[i],
            stable: match stable[i].as_str() {
                "yes" => Some(true),
                "no" => Some(false),
                _ => None,
            },
            start: match start[i].as_str() {
                "drape" => extensor_model::Start::Drape,
                _ => extensor_model::Start::Given,
            },
            undetermined_nodes: undetermined[i] as usize,
        });
    }
    for f in summary["failures"].as_array().into_iter().flatten() {
        let k = f["set_id"].as_u64().unwrap_or(u64::MAX) as usize;
        let scene_path = d.join(f["scene"].as_str().unwrap_or(""));
        let (scene, _): (Scene, _) = Scene::read(&scene_path)?;
        get(&mut by_id, d, k)?.failures.push(CaseFailure {
            set_id: k,
            posture: f["posture"].as_str().unwrap_or("").to_string(),
            load_n: f["load_n"].as_f64().unwrap_or(f64::NAN),
            reason: f["reason"].as_str().unwrap_or("").to_string(),
            scene: Box::new(scene),
        });
    }
    Ok(by_id.into_values().collect())
}
