//! `cargo xtask feasible`: the feasible tendon and fingertip force sets of the full and the
//! trivial model.
//!
//! Writes DIR/feasible/ (complete or not at all): points.parquet (DESIGN.md "Results": model,
//! posture, load, pattern, medial and terminal tendon force, fingertip force and its
//! sagittal projection; and the joint torques, the solver's figures, where each solve started
//! and how many nodes its equilibrium leaves undetermined), areas.json (per model, posture and load: both hulls with their
//! vertices and areas, the full-loading point, the medial/terminal ratio and the angle of the
//! full-loading fingertip force to the distal phalanx, the largest medial and terminal
//! forces; and the full/trivial area ratios), with `--sets N` also set_points.parquet and the
//! 5th-50th-95th percentile bands of every area and ratio over the sets (a set with a pattern
//! that did not solve is left out of them and counted in `sets_left_out`; every such pattern
//! is listed in `set_failed_patterns`; each model's sets are rebuilt on their bones when it
//! is a built-in model, else morphed, as `geometry` records per model); and the figures
//! DIR/figures/feasible_tendon and feasible_fingertip.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use extensor_model::SolverOptions;
use extensor_model::network::{Model, Params, carry_positions};
use extensor_model::skeleton::Posture;
use extensor_montecarlo::MonteCarloExperiment;
use extensor_montecarlo::experiment::repeated;
use extensor_montecarlo::feasible::{PatternPoint, PatternSet, solve_patterns};
use extensor_montecarlo::perturb::Sampler;
use extensor_stats::{Point2, angle_between_deg, convex_hull, percentiles, polygon_area};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::CmdResult;
use super::scene::resolve_posture;
use crate::figures;
use crate::paths;
use crate::progress;
use crate::provenance::{InputFile, Provenance, write_summary};
use crate::stage::StageDir;
use crate::tables::Table;

/// Nodes within this distance of a bone's axis (mm) move with it when a nominal solution is
/// carried over to a perturbed set's bones (every node of the finger).
const CARRY_REACH_MM: f64 = 60.0;

/// Arguments of `cargo xtask feasible`.
#[derive(Args, Clone)]
pub struct FeasibleArgs {
    /// Parameter overrides for the models (e.g. identified ones; entries a model does not
    /// have are left out for it).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// The experiment (default experiments/feasible.json).
    #[arg(long)]
    pub experiment: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Also the first N parameter sets of the Monte Carlo experiment, for percentile bands.
    #[arg(long)]
    pub sets: Option<usize>,
}

/// The experiment file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeasibleExperiment {
    schema: String,
    name: String,
    #[serde(default)]
    description: String,
    /// Model names.
    pub models: Vec<String>,
    /// Posture names.
    pub postures: Vec<String>,
    /// Loads (N).
    pub loads_n: Vec<f64>,
    /// The muscles switched on and off (their order gives the pattern strings).
    pub muscles: Vec<String>,
    /// The structure whose attachment force is the medial tendon's.
    pub medial: String,
    /// The structure whose attachment force is the terminal tendon's.
    pub terminal: String,
    /// The Monte Carlo experiment whose seed and ranges `--sets` uses.
    pub montecarlo: String,
}

impl FeasibleExperiment {
    /// Checks the values that need no model; errors name `file` and the key.
    fn check(&self, file: &Path) -> Result<(), String> {
        let bad = |key: String, msg: String| Err(format!("{}: key `{key}`: {msg}", file.display()));
        for (key, list) in [("models", &self.models), ("postures", &self.postures)] {
            if list.is_empty() {
                return bad(
                    key.into(),
                    format!("must name at least one {}", &key[..key.len() - 1]),
                );
            }
            if let Some((_, j)) = repeated(list) {
                return bad(
                    format!("{key}[{j}]"),
                    format!("{:?} is listed twice", list[j]),
                );
            }
        }
        if self.loads_n.is_empty() {
            return bad("loads_n".into(), "must give at least one load".into());
        }
        let max = extensor_model::scene::MAX_FORCE;
        for (i, &l) in self.loads_n.iter().enumerate() {
            if !(l.is_finite() && l > 0.0 && l <= max) {
                return bad(
                    format!("loads_n[{i}]"),
                    format!("must be finite, > 0 and <= {max} N, is {l}"),
                );
            }
        }
        if let Some((_, j)) = repeated(&self.loads_n) {
            return bad(
                format!("loads_n[{j}]"),
                format!("{} N is listed twice", self.loads_n[j]),
            );
        }
        if self.muscles.is_empty() || self.muscles.len() > 8 {
            return bad(
                "muscles".into(),
                "between 1 and 8 muscles (2^n patterns)".into(),
            );
        }
        if let Some((_, j)) = repeated(&self.muscles) {
            return bad(
                format!("muscles[{j}]"),
                format!("{:?} is listed twice", self.muscles[j]),
            );
        }
        Ok(())
    }

    /// Checks that `model` (the experiment's model `name`) has every muscle and both
    /// structures; errors name `file` and the key.
    fn check_model(&self, file: &Path, name: &str, model: &Model) -> Result<(), String> {
        let bad = |key: String, msg: String| Err(format!("{}: key `{key}`: {msg}", file.display()));
        for (i, m) in self.muscles.iter().enumerate() {
            if !model.file.muscles.iter().any(|x| &x.name == m) {
                return bad(
                    format!("muscles[{i}]"),
                    format!("model {name:?} ({}) has no muscle {m:?}", model.source),
                );
            }
        }
        for (key, s) in [("medial", &self.medial), ("terminal", &self.terminal)] {
            if !model.has_structure(s) {
                return bad(
                    key.into(),
                    format!("model {name:?} ({}) has no structure {s:?}", model.source),
                );
            }
        }
        Ok(())
    }
}

/// One model, posture and load: its points and the geometry of its sets.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    /// Model name.
    pub model: String,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Area of the tendon-force hull (N²).
    pub tendon_area_n2: f64,
    /// Area of the sagittal fingertip-force hull (N²).
    pub fingertip_area_n2: f64,
    /// The all-on pattern's point.
    pub full_loading: serde_json::Value,
    /// Angle between the full-loading sagittal fingertip force and the distal phalanx (deg).
    pub full_loading_angle_deg: Option<f64>,
    /// Medial over terminal tendon force at full loading.
    pub medial_terminal_ratio: f64,
    /// The largest medial and terminal tendon forces over the patterns (N).
    pub max_medial_n: f64,
    /// The largest terminal tendon force (N).
    pub max_terminal_n: f64,
    /// Counter-clockwise hull vertices (N).
    pub tendon_hull: Vec<Point2>,
    /// Counter-clockwise hull vertices (N).
    pub fingertip_hull: Vec<Point2>,
    /// The distal phalanx's long axis in the sagittal plane.
    pub distal_axis: Option<[f64; 2]>,
    /// Solver figures: Newton iterations over the patterns, the worst residual (N).
    pub iterations: usize,
    /// The worst residual (N).
    pub worst_residual_n: f64,
    /// Patterns that did not solve.
    pub failed_patterns: Vec<String>,
    #[serde(skip)]
    points: Vec<PatternPoint>,
    /// The all-on pattern's node positions, kept for the nominal records only (the perturbed
    /// sets' fallbacks); `None` in a perturbed set's record.
    #[serde(skip)]
    all_on: Option<Vec<nalgebra::Point3<f64>>>,
}

/// What a run hands to reproduce-paper's report.
pub struct Outcome {
    /// The nominal records.
    pub records: Vec<Record>,
    /// Solves.
    pub solves: usize,
    /// Patterns of the perturbed sets (`--sets`) that did not solve (listed in areas.json
    /// `set_failed_patterns`).
    pub set_failures: usize,
    /// The perturbed sets left out of the bands because one of their patterns did not solve.
    pub sets_left_out: usize,
}

/// Runs the command.
pub fn run(a: FeasibleArgs) -> CmdResult {
    let start = Instant::now();
    let o = execute(&a)?;
    for r in &o.records {
        eprintln!(
            "{:>8} {:>11} {:>4} N: tendon area {:7.2} N², fingertip area {:6.2} N², full loading {:.2}/{:.2} N, angle {:.1} deg",
            r.model,
            r.posture,
            r.load_n,
            r.tendon_area_n2,
            r.fingertip_area_n2,
            r.full_loading["medial_n"].as_f64().unwrap_or(f64::NAN),
            r.full_loading["terminal_n"].as_f64().unwrap_or(f64::NAN),
            r.full_loading_angle_deg.unwrap_or(f64::NAN)
        );
    }
    eprintln!(
        "feasible: {} solves, {:.1} s; wrote {}",
        o.solves,
        start.elapsed().as_secs_f64(),
        a.out.join("feasible").display()
    );
    let failed: usize = o.records.iter().map(|r| r.failed_patterns.len()).sum();
    if failed > 0 {
        eprintln!("{failed} nominal patterns did not solve (listed in areas.json `records`)");
    }
    if o.set_failures > 0 {
        eprintln!(
            "{} patterns of the perturbed sets did not solve (listed in areas.json \
             `set_failed_patterns`); {} sets left out of the bands",
            o.set_failures, o.sets_left_out
        );
    }
    if failed > 0 || o.set_failures > 0 {
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// `params` without the structures, strings and pulleys `model` does not have.
pub fn restrict(params: &Params, model: &Model) -> Params {
    let mut p = params.clone();
    p.structures.retain(|s, _| model.has_structure(s));
    p.strings.retain(|s, _| model.string_index(s).is_some());
    p.pulleys.retain(|s, _| model.skeleton.has_pulley(s));
    p
}

/// The geometry of one model, posture and load from its pattern points.
fn record(model: &str, posture: &str, load: f64, set: &PatternSet) -> Record {
    let pts = &set.points;
    let tendon: Vec<Point2> = pts.iter().map(|p| [p.medial_n, p.terminal_n]).collect();
    let tip: Vec<Point2> = pts.iter().map(|p| p.tip_sagittal_n).collect();
    let tendon_hull = convex_hull(&tendon);
    let fingertip_hull = convex_hull(&tip);
    let full = pts.iter().find(|p| p.pattern.chars().all(|c| c == '1'));
    let angle = full.and_then(|f| {
        set.distal_axis
            .and_then(|axis| angle_between_deg(f.tip_sagittal_n, axis).ok())
    });
    Record {
        model: model.to_string(),
        posture: posture.to_string(),
        load_n: load,
        tendon_area_n2: polygon_area(&tendon_hull).abs(),
        fingertip_area_n2: polygon_area(&fingertip_hull).abs(),
        full_loading: full.map_or(serde_json::Value::Null, |f| {
            json!({
                "medial_n": f.medial_n, "terminal_n": f.terminal_n,
                "tip_n": f.tip_n, "tip_sagittal_n": f.tip_sagittal_n,
            })
        }),
        full_loading_angle_deg: angle,
        medial_terminal_ratio: full.map_or(f64::NAN, |f| f.medial_n / f.terminal_n),
        max_medial_n: pts.iter().map(|p| p.medial_n).fold(0.0, f64::max),
        max_terminal_n: pts.iter().map(|p| p.terminal_n).fold(0.0, f64::max),
        tendon_hull,
        fingertip_hull,
        distal_axis: set.distal_axis,
        iterations: pts.iter().map(|p| p.iterations).sum(),
        worst_residual_n: pts.iter().map(|p| p.max_residual_n).fold(0.0, f64::max),
        failed_patterns: set
            .failures
            .iter()
            .map(|f| format!("{}: {}", f.pattern, f.reason))
            .collect(),
        points: pts.clone(),
        all_on: None,
    }
}

/// Solves every model x posture x load of `exp` for the models `models` (one per experiment
/// model, parameters applied), in parallel over models and postures, every pattern by the
/// rule (from its own drape: extensor_montecarlo::feasible).
/// `nominal`, when given, holds the nominal records (and `nominal_models` their models):
/// each group's first all-on pattern then falls back, should its drape not solve, on the
/// nominal one carried over to the group's bones; a later load's on the first load's.
fn solve_all(
    exp: &FeasibleExperiment,
    models: &[Model],
    postures: &[(String, Posture)],
    opts: &SolverOptions,
    nominal: Option<(&[Record], &[Model])>,
    on_group: &(dyn Fn() + Sync),
) -> Result<Vec<Record>, Box<dyn std::error::Error + Send + Sync>> {
    let groups: Vec<(usize, usize)> = (0..models.len())
        .flat_map(|m| (0..postures.len()).map(move |p| (m, p)))
        .collect();
    let per_group: Vec<Result<Vec<Record>, String>> = groups
        .par_iter()
        .map(|&(mi, pi)| {
            let mut out = Vec::new();
            let mut start: Option<Vec<nalgebra::Point3<f64>>> =
                nominal.and_then(|(records, nominal_models)| {
                    let r = records.iter().find(|r| {
                        r.model == exp.models[mi]
                            && r.posture == postures[pi].0
                            && Some(&r.load_n) == exp.loads_n.first()
                    })?;
                    Some(carry_positions(
                        r.all_on.as_ref()?,
                        &nominal_models[mi].skeleton,
                        &models[mi].skeleton,
                        postures[pi].1,
                        CARRY_REACH_MM,
                    ))
                });
            for &load in &exp.loads_n {
                let set = solve_patterns(
                    &models[mi],
                    postures[pi].1,
                    load,
                    &exp.muscles,
                    &exp.medial,
                    &exp.terminal,
                    opts,
                    start.as_deref(),
                )
                .map_err(|e| format!("{} {} {load} N: {e}", exp.models[mi], postures[pi].0))?;
                let mut r = record(&exp.models[mi], &postures[pi].0, load, &set);
                if nominal.is_none() {
                    r.all_on = set.all_on.clone();
                }
                start = set.all_on;
                out.push(r);
            }
            on_group();
            Ok(out)
        })
        .collect();
    let mut records = Vec::new();
    for g in per_group {
        records.extend(g?);
    }
    Ok(records)
}

/// Runs `feasible` and writes its folder and figures.
pub fn execute(a: &FeasibleArgs) -> Result<Outcome, Box<dyn std::error::Error>> {
    let exp_path = a
        .experiment
        .clone()
        .unwrap_or_else(|| paths::default_file("experiments/feasible.json"));
    let exp: FeasibleExperiment =
        paths::read_experiment(&exp_path, |e: &FeasibleExperiment| &e.schema)?;
    exp.check(&exp_path)?;
    if let Some(n) = a.sets
        && (n == 0 || n > extensor_montecarlo::experiment::MAX_SETS)
    {
        return Err(format!(
            "--sets {n}: must be between 1 and {}",
            extensor_montecarlo::experiment::MAX_SETS
        )
        .into());
    }
    let mut files = vec![InputFile::of("experiment", &exp_path)?];
    let base = match &a.params {
        Some(p) => {
            files.push(InputFile::of("params", p)?);
            Params::read(p)?
        }
        None => Params::none(),
    };
    let mut raw = Vec::new();
    let mut models = Vec::new();
    // How each model's perturbed sets follow their bones (rebuilt for a built-in model).
    let mut geometries = Vec::new();
    for m in &exp.models {
        let path = paths::model_in(&exp_path, "models", m)?;
        files.push(path.input("model")?);
        let model = path.load()?;
        exp.check_model(&exp_path, m, &model)?;
        geometries.push(super::montecarlo::geometry_of(&model));
        // Only the experiment's muscles pull: the rest of the network is left out
        // (Model::restricted_to: it carries nothing).
        let applied = restrict(&base, &model)
            .apply(
                &model,
                &a.params
                    .as_ref()
                    .map_or("-".into(), |p| p.display().to_string()),
            )?
            .restricted_to(&exp.muscles);
        raw.push(model);
        models.push(applied);
    }
    let mut postures = Vec::new();
    for p in &exp.postures {
        postures.push((p.clone(), resolve_posture(p)?));
    }
    let opts = SolverOptions::default();
    let groups = (models.len() * postures.len()) as u64;
    let bar = progress::bar("feasible", groups);
    let records = solve_all(&exp, &models, &postures, &opts, None, &|| bar.inc(1))
        .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    // A scene without a fingertip or joints reads no fingertip force: say so rather than
    // report a zero fingertip area.
    for r in &records {
        if let Some(p) = r
            .points
            .iter()
            .find(|p| !p.tip_sagittal_n.iter().all(|v| v.is_finite()))
        {
            return Err(format!(
                "model {:?} ({}), {} {} N, pattern {}: the fingertip force is not finite \
                 (does the model's scene have a fingertip and joints?)",
                r.model,
                paths::model_in(&exp_path, "models", &r.model)?.display(),
                r.posture,
                r.load_n,
                p.pattern
            )
            .into());
        }
    }
    let patterns = 1usize << exp.muscles.len();
    let mut solves = records.len() * (patterns - 1);
    // The perturbed sets, for percentile bands.
    let mut set_records: Vec<(usize, Vec<Record>)> = Vec::new();
    if let Some(n) = a.sets {
        let mc_path = paths::named_in(&exp_path, "montecarlo", &exp.montecarlo)?;
        files.push(InputFile::of("montecarlo experiment", &mc_path)?);
        let mut mc = MonteCarloExperiment::parse(
            &paths::read_text(&mc_path)?,
            &mc_path.display().to_string(),
        )?;
        mc.sets = n;
        // The draws come from the first model's perturbables (the full model's: it has every
        // string the trivial one has), so that a set perturbs both models alike.
        let first = restrict(&base, &raw[0]).apply(&raw[0], "base parameters")?;
        let study = Sampler::new(&mc, &first)?;
        let bar = progress::bar("feasible sets", n as u64);
        let per_set: Vec<Result<(usize, Vec<Record>), String>> = (0..n)
            .into_par_iter()
            .map(|k| {
                let draws = study.draws(k);
                let mut set_models = Vec::new();
                for (m, (geometry, _)) in raw.iter().zip(&geometries) {
                    let kept: Vec<_> = draws
                        .iter()
                        .filter(|d| d.quantity.applies_to(m))
                        .cloned()
                        .collect();
                    let p = extensor_montecarlo::perturb::params_of(&restrict(&base, m), &kept);
                    set_models.push(
                        geometry
                            .apply(&p, m, &format!("set {k}"))
                            .map_err(|e| e.to_string())?
                            .restricted_to(&exp.muscles),
                    );
                }
                let r = solve_all(
                    &exp,
                    &set_models,
                    &postures,
                    &opts,
                    Some((&records, &models)),
                    &|| {},
                )
                .map_err(|e| format!("set {k}: {e}"))?;
                bar.inc(1);
                Ok((k, r))
            })
            .collect();
        bar.finish_and_clear();
        for r in per_set {
            set_records.push(r?);
        }
        solves += set_records.len() * records.len() * (patterns - 1);
    }
    let dir = a.out.join("feasible");
    let stage = StageDir::begin(&dir)?;
    write_points(&records, &stage.path().join("points.parquet"))?;
    if !set_records.is_empty() {
        let rows: Vec<(usize, &Record, &PatternPoint)> = set_records
            .iter()
            .flat_map(|(k, rs)| {
                rs.iter()
                    .flat_map(move |r| r.points.iter().map(move |p| (*k, r, p)))
            })
            .collect();
        Table::of(&rows)
            .u64("set_id", |(k, _, _)| *k as u64)
            .str("model", |(_, r, _)| r.model.clone())
            .str("posture", |(_, r, _)| r.posture.clone())
            .f64("load_n", |(_, r, _)| r.load_n)
            .str("pattern", |(_, _, p)| p.pattern.clone())
            .f64("medial_n", |(_, _, p)| p.medial_n)
            .f64("terminal_n", |(_, _, p)| p.terminal_n)
            .f64("tip_sagittal_x_n", |(_, _, p)| p.tip_sagittal_n[0])
            .f64("tip_sagittal_y_n", |(_, _, p)| p.tip_sagittal_n[1])
            .str("start", |(_, _, p)| p.start.name().to_string())
            .u64("undetermined_nodes", |(_, _, p)| {
                p.undetermined_nodes as u64
            })
            .write_parquet(&stage.path().join("set_points.parquet"))?;
    }
    let set_failures: usize = set_records
        .iter()
        .flat_map(|(_, rs)| rs)
        .map(|r| r.failed_patterns.len())
        .sum();
    let sets_left_out = set_records.iter().filter(|(_, rs)| !set_solved(rs)).count();
    let mut summary = summary(&exp, &records, &set_records, &files);
    summary["geometry"] = json!(
        exp.models
            .iter()
            .zip(&geometries)
            .map(|(m, (g, why))| (m.clone(), json!({"rule": g.name(), "why": why})))
            .collect::<serde_json::Map<String, serde_json::Value>>()
    );
    write_summary(&stage.path().join("areas.json"), &summary)?;
    stage.commit()?;
    draw(&a.out.join("figures"), &exp, &records)?;
    Ok(Outcome {
        records,
        solves,
        set_failures,
        sets_left_out,
    })
}

fn write_points(records: &[Record], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let rows: Vec<(&Record, &PatternPoint)> = records
        .iter()
        .flat_map(|r| r.points.iter().map(move |p| (r, p)))
        .collect();
    Table::of(&rows)
        .str("model", |(r, _)| r.model.clone())
        .str("posture", |(r, _)| r.posture.clone())
        .f64("load_n", |(r, _)| r.load_n)
        .str("pattern", |(_, p)| p.pattern.clone())
        .f64("medial_n", |(_, p)| p.medial_n)
        .f64("terminal_n", |(_, p)| p.terminal_n)
        .f64("tip_fx_n", |(_, p)| p.tip_n[0])
        .f64("tip_fy_n", |(_, p)| p.tip_n[1])
        .f64("tip_fz_n", |(_, p)| p.tip_n[2])
        .f64("tip_sagittal_x_n", |(_, p)| p.tip_sagittal_n[0])
        .f64("tip_sagittal_y_n", |(_, p)| p.tip_sagittal_n[1])
        .f64("mcp_flexion_torque_nmm", |(_, p)| {
            p.torques_nmm
                .get("mcp_flexion")
                .copied()
                .unwrap_or(f64::NAN)
        })
        .f64("pip_flexion_torque_nmm", |(_, p)| {
            p.torques_nmm
                .get("pip_flexion")
                .copied()
                .unwrap_or(f64::NAN)
        })
        .f64("dip_flexion_torque_nmm", |(_, p)| {
            p.torques_nmm
                .get("dip_flexion")
                .copied()
                .unwrap_or(f64::NAN)
        })
        .u64("iterations", |(_, p)| p.iterations as u64)
        .f64("max_residual_n", |(_, p)| p.max_residual_n)
        .str("start", |(_, p)| p.start.name().to_string())
        .u64("undetermined_nodes", |(_, p)| p.undetermined_nodes as u64)
        .write_parquet(path)
}

/// The band (5th, 50th, 95th percentile) of `values`, or nulls when empty.
fn band(values: &[f64]) -> serde_json::Value {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    match percentiles(&finite, &[0.05, 0.5, 0.95]) {
        Ok(q) => json!({"p05": q[0], "median": q[1], "p95": q[2], "sets": finite.len()}),
        Err(_) => serde_json::Value::Null,
    }
}

/// Whether every pattern of a perturbed set solved (else it is left out of the bands).
fn set_solved(records: &[Record]) -> bool {
    records.iter().all(|r| r.failed_patterns.is_empty())
}

fn summary(
    exp: &FeasibleExperiment,
    records: &[Record],
    all_sets: &[(usize, Vec<Record>)],
    files: &[InputFile],
) -> serde_json::Value {
    // Every failed pattern of the perturbed sets; a set with one is left out of the bands
    // (its hulls lack points).
    let set_failed_patterns: Vec<serde_json::Value> = all_sets
        .iter()
        .flat_map(|(k, rs)| {
            rs.iter().flat_map(move |r| {
                r.failed_patterns.iter().map(move |f| {
                    json!({
                        "set_id": k, "model": r.model, "posture": r.posture,
                        "load_n": r.load_n, "pattern_and_reason": f,
                    })
                })
            })
        })
        .collect();
    let sets: Vec<&(usize, Vec<Record>)> =
        all_sets.iter().filter(|(_, rs)| set_solved(rs)).collect();
    let find = |rs: &[Record], m: &str, p: &str, l: f64| {
        rs.iter()
            .find(|r| r.model == m && r.posture == p && r.load_n == l)
            .cloned()
    };
    let mut comparisons = Vec::new();
    if exp.models.len() == 2 {
        let (m0, m1) = (&exp.models[0], &exp.models[1]);
        for p in &exp.postures {
            for &l in &exp.loads_n {
                let (Some(a), Some(b)) = (find(records, m0, p, l), find(records, m1, p, l)) else {
                    continue;
                };
                let ratios = |f: &dyn Fn(&Record) -> f64| -> Vec<f64> {
                    sets.iter()
                        .filter_map(|(_, rs)| {
                            Some(f(&find(rs, m0, p, l)?) / f(&find(rs, m1, p, l)?))
                        })
                        .collect()
                };
                comparisons.push(json!({
                    "posture": p, "load_n": l,
                    "models": [m0, m1],
                    "tendon_area_ratio": a.tendon_area_n2 / b.tendon_area_n2,
                    "fingertip_area_ratio": a.fingertip_area_n2 / b.fingertip_area_n2,
                    "tendon_area_ratio_band": band(&ratios(&|r| r.tendon_area_n2)),
                    "fingertip_area_ratio_band": band(&ratios(&|r| r.fingertip_area_n2)),
                }));
            }
        }
    }
    let bands: Vec<serde_json::Value> = if all_sets.is_empty() {
        Vec::new()
    } else {
        records
            .iter()
            .map(|r| {
                let of = |f: &dyn Fn(&Record) -> f64| -> Vec<f64> {
                    sets.iter()
                        .filter_map(|(_, rs)| find(rs, &r.model, &r.posture, r.load_n).map(|x| f(&x)))
                        .collect()
                };
                json!({
                    "model": r.model, "posture": r.posture, "load_n": r.load_n,
                    "tendon_area_n2": band(&of(&|x| x.tendon_area_n2)),
                    "fingertip_area_n2": band(&of(&|x| x.fingertip_area_n2)),
                    "full_loading_angle_deg": band(&of(&|x| x.full_loading_angle_deg.unwrap_or(f64::NAN))),
                    "medial_terminal_ratio": band(&of(&|x| x.medial_terminal_ratio)),
                })
            })
            .collect()
    };
    let mut per_model: BTreeMap<String, f64> = BTreeMap::new();
    for r in records {
        *per_model.entry(r.model.clone()).or_default() += r.tendon_area_n2;
    }
    json!({
        "schema": "extensor-feasible/1",
        "experiment": exp,
        "records": records,
        "comparisons": comparisons,
        "sets": all_sets.len(),
        "sets_left_out": all_sets.len() - sets.len(),
        "set_failed_patterns": set_failed_patterns,
        "bands": bands,
        "inputs": files,
        "equilibrium_rule": "every pattern the equilibrium reached from its own drape (a cold solve of the network its loaded muscles reach; extensor_model::equilibrium), whatever the other patterns; only where that did not converge to a minimum, from its parent pattern's (points.parquet `start`)",
        "angle_definition": "angle between the full-loading fingertip force's sagittal projection and the distal phalanx's long axis (DIP centre to fingertip) in the sagittal plane, 0-180 deg",
        "provenance": Provenance::now(),
    })
}

fn draw(
    dir: &Path,
    exp: &FeasibleExperiment,
    records: &[Record],
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let sets = |tendon: bool| -> Vec<figures::feasible::FeasibleSet> {
        records
            .iter()
            .map(|r| figures::feasible::FeasibleSet {
                model: r.model.clone(),
                posture: r.posture.clone(),
                load_n: r.load_n,
                points: r
                    .points
                    .iter()
                    .map(|p| {
                        if tendon {
                            [p.medial_n, p.terminal_n]
                        } else {
                            p.tip_sagittal_n
                        }
                    })
                    .collect(),
                hull: if tendon {
                    r.tendon_hull.clone()
                } else {
                    r.fingertip_hull.clone()
                },
                full_loading: r
                    .points
                    .iter()
                    .find(|p| p.pattern.chars().all(|c| c == '1'))
                    .map_or([f64::NAN; 2], |p| {
                        if tendon {
                            [p.medial_n, p.terminal_n]
                        } else {
                            p.tip_sagittal_n
                        }
                    }),
            })
            .collect()
    };
    let mut orientation = Vec::new();
    for p in &exp.postures {
        if let Some(axis) = records
            .iter()
            .find(|r| &r.posture == p)
            .and_then(|r| r.distal_axis)
        {
            orientation.push((p.clone(), axis));
        }
    }
    figures::feasible::draw(
        &dir.join("feasible_tendon"),
        &figures::feasible::FeasibleFigure {
            title: "Feasible tendon force sets: full vs trivial model".into(),
            x_label: "medial tendon force (N)".into(),
            y_label: "terminal tendon force (N)".into(),
            sets: sets(true),
            postures: exp.postures.clone(),
            models: exp.models.clone(),
            loads_n: exp.loads_n.clone(),
            orientation: Vec::new(),
        },
    )?;
    figures::feasible::draw(
        &dir.join("feasible_fingertip"),
        &figures::feasible::FeasibleFigure {
            title: "Feasible fingertip force sets (sagittal plane): full vs trivial model".into(),
            x_label: "fingertip force, distal (N)".into(),
            y_label: "fingertip force, dorsal (N)".into(),
            sets: sets(false),
            postures: exp.postures.clone(),
            models: exp.models.clone(),
            loads_n: exp.loads_n.clone(),
            orientation,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn experiment() -> FeasibleExperiment {
        FeasibleExperiment {
            schema: "extensor-experiment/1".into(),
            name: "t".into(),
            description: String::new(),
            models: vec!["full".into(), "trivial".into()],
            postures: vec!["extension".into()],
            loads_n: vec![2.9],
            muscles: vec!["EDC".into()],
            medial: "medial_tendon".into(),
            terminal: "terminal_tendon".into(),
            montecarlo: "experiments/montecarlo.json".into(),
        }
    }

    /// A record of area `area` (a square tendon hull), with `failed` failed patterns.
    fn rec(model: &str, area: f64, failed: &[&str]) -> Record {
        let side = area.sqrt();
        let point = |pattern: &str, m: f64, t: f64| PatternPoint {
            pattern: pattern.into(),
            medial_n: m,
            terminal_n: t,
            tip_n: [0.0; 3],
            tip_sagittal_n: [m, t],
            torques_nmm: BTreeMap::new(),
            iterations: 1,
            max_residual_n: 0.0,
            start: extensor_model::Start::Drape,
            undetermined_nodes: 0,
        };
        let set = PatternSet {
            points: vec![
                point("11", side, side),
                point("10", side, 0.0),
                point("01", 0.0, side),
                point("00", 0.0, 0.0),
            ],
            all_on: None,
            failures: failed
                .iter()
                .map(|p| extensor_montecarlo::feasible::PatternFailure {
                    pattern: (*p).into(),
                    reason: "did not converge".into(),
                })
                .collect(),
            distal_axis: None,
        };
        record(model, "extension", 2.9, &set)
    }

    /// A perturbed set with a failed pattern is listed in `set_failed_patterns`, counted in
    /// `sets_left_out` and left out of the bands and the ratio bands.
    #[test]
    fn sets_with_failed_patterns_are_listed_and_left_out_of_the_bands() {
        let exp = experiment();
        let nominal = vec![rec("full", 4.0, &[]), rec("trivial", 1.0, &[])];
        let sets = vec![
            (0, vec![rec("full", 4.0, &[]), rec("trivial", 1.0, &[])]),
            // Its hulls lack a point: were it kept, its ratio (100) would move the band.
            (
                1,
                vec![rec("full", 100.0, &["10"]), rec("trivial", 1.0, &[])],
            ),
            (2, vec![rec("full", 9.0, &[]), rec("trivial", 1.0, &[])]),
        ];
        let s = summary(&exp, &nominal, &sets, &[]);
        assert_eq!(s["sets"], 3);
        assert_eq!(s["sets_left_out"], 1);
        let failed = s["set_failed_patterns"].as_array().unwrap();
        assert_eq!(failed.len(), 1);
        assert_eq!(failed[0]["set_id"], 1);
        assert_eq!(failed[0]["model"], "full");
        assert_eq!(failed[0]["posture"], "extension");
        assert_eq!(failed[0]["load_n"], 2.9);
        assert_eq!(failed[0]["pattern_and_reason"], "10: did not converge");
        let band = &s["bands"][0]["tendon_area_n2"];
        assert_eq!(band["sets"], 2, "{band}");
        assert!(band["p95"].as_f64().unwrap() <= 9.0 + 1e-9, "{band}");
        let ratio = &s["comparisons"][0]["tendon_area_ratio_band"];
        assert_eq!(ratio["sets"], 2, "{ratio}");
        assert!(ratio["p95"].as_f64().unwrap() <= 9.0 + 1e-9, "{ratio}");
    }
}
