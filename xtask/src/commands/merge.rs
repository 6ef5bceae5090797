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
use extensor_model::scene::Scene;
use extensor_montecarlo::{
    BundleMean, CaseFailure, CaseStats, FiberForce, Perturbed, Quantity, SetResult,
};
use extensor_study::files::{self, ResultFile};

use super::CmdResult;
use super::montecarlo::{RunFile, Summary};
use crate::paths;
use crate::provenance;
use crate::stage::StageDir;
use crate::tables::ReadTable;
use extensor_study::shard::{self, Shard};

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
    let mut manifests: Vec<Summary> = Vec::new();
    for d in &dirs {
        manifests.push(files::read_result(&d.join("summary.json"))?);
    }
    let first = &manifests[0];
    for (d, m) in dirs.iter().zip(&manifests).skip(1) {
        if let Some(key) = first.differs_from(m) {
            return Err(format!(
                "{}: its {key} differs from that of {}: parts of different runs cannot be merged",
                d.display(),
                dirs[0].display()
            )
            .into());
        }
    }
    let parts: Vec<(String, Shard)> = dirs
        .iter()
        .zip(&manifests)
        .map(|(d, m)| (d.display().to_string(), m.shard))
        .collect();
    let n = shard::check_complete(&parts)?;
    let mut results: Vec<SetResult> = Vec::new();
    for (d, m) in dirs.iter().zip(&manifests) {
        results.extend(read_part(d, m)?);
    }
    results.sort_by_key(|r| r.set_id);
    // The study again (its nominal solves give the summary's nominal figures).
    let exp = first.experiment.clone();
    let model_path = paths::model(&exp.model);
    let model = model_path.load()?;
    let inputs = &first.inputs;
    // The merge solves the nominal model again: the files it reads for that (the model, its
    // skeleton, the postures) must be those the shards read.
    for now in super::montecarlo::model_inputs(&model_path, &model)? {
        if let Some(f) = inputs.iter().find(|f| f.role == now.role)
            && now.sha256 != f.sha256
        {
            return Err(format!(
                "{}: the {} file changed since the shards ran",
                now.path, now.role
            )
            .into());
        }
    }
    let study = super::montecarlo::study_of(model, first.base_params.clone(), exp)?;
    let dir = a.out.join("montecarlo");
    let stage = StageDir::begin(&dir)?;
    let summary =
        super::montecarlo::write_tables(&study, &results, inputs, Shard::ALL, stage.path())?;
    files::write_result(
        &stage.path().join("run.json"),
        &RunFile {
            schema: RunFile::SCHEMA.into(),
            provenance: provenance::now(),
            wall_s: None,
            threads: None,
            merged_from: Some(dirs.iter().map(|d| d.display().to_string()).collect()),
        },
    )?;
    stage.commit()?;
    eprintln!(
        "merge: {} shards, {} sets, {} solves ({} failed); wrote {}",
        n,
        results.len(),
        summary.solver.solves,
        summary.solver.failures,
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// A shard's sets, read back from its tables, summary and failed scenes.
fn read_part(d: &Path, summary: &Summary) -> Res<Vec<SetResult>> {
    let ids = &summary.set_ids;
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
        t.opt_bools("stable")?,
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
            stable: stable[i],
            start: match start[i].as_str() {
                "drape" => extensor_model::Start::Drape,
                _ => extensor_model::Start::Given,
            },
            undetermined_nodes: undetermined[i] as usize,
        });
    }
    for f in &summary.failures {
        let (scene, _): (Scene, _) = Scene::read(&d.join(&f.scene))?;
        get(&mut by_id, d, f.set_id)?.failures.push(CaseFailure {
            set_id: f.set_id,
            posture: f.posture.clone(),
            load_n: f.load_n,
            reason: f.reason.clone(),
            scene: Box::new(scene),
        });
    }
    Ok(by_id.into_values().collect())
}
