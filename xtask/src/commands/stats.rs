//! `cargo xtask stats`: the study's statistics on a Monte Carlo run, and `cargo xtask
//! anova` on any table a user brings.
//!
//! `stats` reads DIR/montecarlo and writes DIR/stats/ (complete or not at all): anova.json
//! (per load, the two-way ANOVA of the bundles' mean forces, bundle x posture with
//! interaction: rows `{load_n, term, df, sum_sq, mean_sq, f, p}`, on the sets observed in
//! every posture of that load, `dropped_sets` naming the others), anova.txt (the same laid
//! out like R's `summary(aov(...))`), fiber_percentiles.parquet (5th, 50th and 95th
//! percentile of every fibre's force over the sets, per posture and load, type 7 as numpy's
//! and R's defaults) and bundle_percentiles.parquet (the same for the bundles' means); and
//! the figure DIR/figures/fiber_forces.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use extensor_stats::{TwoWayAnova, complete_cases, format_anova_table, percentiles, two_way_anova};
use serde_json::json;

use super::CmdResult;
use crate::figures;
use crate::provenance::{Provenance, write_summary};
use crate::stage::StageDir;
use crate::tables::{ReadTable, Table};

/// Arguments of `cargo xtask stats`.
#[derive(Args, Clone)]
pub struct StatsArgs {
    /// The results folder: reads DIR/montecarlo, writes DIR/stats.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

/// Arguments of `cargo xtask anova`.
#[derive(Args)]
pub struct AnovaArgs {
    /// A CSV or Parquet file, one row per observation.
    #[arg(long)]
    pub input: PathBuf,
    /// The response column (numeric).
    #[arg(long)]
    pub response: String,
    /// The two factor columns, A,B (numbers or text).
    #[arg(long)]
    pub factors: String,
    /// Also write the table as JSON rows {term, df, sum_sq, mean_sq, f, p}.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The quantiles reported.
pub const QUANTILES: [f64; 3] = [0.05, 0.5, 0.95];

/// One ANOVA per load.
pub struct LoadAnova {
    /// The load (N).
    pub load_n: f64,
    /// Its table.
    pub anova: TwoWayAnova,
}

/// What `stats` computed, for reproduce-paper's report.
pub struct Outcome {
    /// The ANOVA per load.
    pub anovas: Vec<LoadAnova>,
    /// The folder written.
    pub dir: PathBuf,
}

/// Runs `stats`.
pub fn run(a: StatsArgs) -> CmdResult {
    let o = execute(&a.out)?;
    for l in &o.anovas {
        eprintln!(
            "two-way ANOVA of the bundles' mean forces at {} N:\n{}",
            l.load_n,
            format_anova_table(&l.anova)
        );
    }
    eprintln!("stats: wrote {}", o.dir.display());
    Ok(ExitCode::SUCCESS)
}

fn key(load: f64) -> String {
    format!("{load}")
}

/// Computes and writes the statistics of `out`/montecarlo into `out`/stats.
pub fn execute(out: &Path) -> Result<Outcome, Box<dyn std::error::Error>> {
    let mc = out.join("montecarlo");
    let bundles = ReadTable::read(&mc.join("bundle_means.parquet"))?;
    let fibers = ReadTable::read(&mc.join("fiber_forces.parquet"))?;
    let b_load = bundles.f64s("load_n")?;
    let b_bundle = bundles.strings("bundle")?;
    let b_posture = bundles.strings("posture")?;
    let b_force = bundles.f64s("mean_force_n")?;
    let b_set: Vec<u64> = bundles
        .f64s("set_id")?
        .into_iter()
        .map(|v| v as u64)
        .collect();
    let mut loads: Vec<f64> = Vec::new();
    for l in &b_load {
        if !loads.contains(l) {
            loads.push(*l);
        }
    }
    let mut anovas = Vec::new();
    let mut rows = Vec::new();
    let mut text = String::new();
    let mut dropped_sets = Vec::new();
    for &load in &loads {
        let at_load: Vec<usize> = (0..b_load.len()).filter(|&i| b_load[i] == load).collect();
        let sets: Vec<u64> = at_load.iter().map(|&i| b_set[i]).collect();
        let bundle: Vec<&str> = at_load.iter().map(|&i| b_bundle[i].as_str()).collect();
        let posture: Vec<&str> = at_load.iter().map(|&i| b_posture[i].as_str()).collect();
        // A Monte Carlo run with --allow-failures lacks the rows of the solves that failed:
        // the ANOVA keeps the sets observed in every bundle x posture cell of this load.
        let complete = complete_cases(&sets, &bundle, &posture)?;
        if !complete.dropped.is_empty() {
            eprintln!(
                "note: load {load} N: the ANOVA leaves out sets {:?}, each missing a posture \
                 (a failed solve)",
                complete.dropped
            );
            dropped_sets.push(json!({"load_n": load, "sets": complete.dropped}));
        }
        let y: Vec<f64> = complete.kept.iter().map(|&k| b_force[at_load[k]]).collect();
        let a: Vec<&str> = complete.kept.iter().map(|&k| bundle[k]).collect();
        let b: Vec<&str> = complete.kept.iter().map(|&k| posture[k]).collect();
        let anova = two_way_anova(&y, &a, &b, "bundle", "posture").map_err(|e| {
            format!(
                "{}: load {load} N: {e}",
                mc.join("bundle_means.parquet").display()
            )
        })?;
        for r in &anova.rows {
            rows.push(json!({
                "load_n": load, "term": r.term, "df": r.df, "sum_sq": r.sum_sq,
                "mean_sq": r.mean_sq, "f": r.f, "p": r.p,
            }));
        }
        let left_out = if complete.dropped.is_empty() {
            String::new()
        } else {
            format!(
                " (sets {:?} left out, each missing a posture)",
                complete.dropped
            )
        };
        let _ = writeln!(
            text,
            "Two-way ANOVA of the bundles' mean forces (mean_force_n ~ bundle * posture), load {load} N, {} observations{left_out}:\n{}",
            y.len(),
            format_anova_table(&anova)
        );
        anovas.push(LoadAnova {
            load_n: load,
            anova,
        });
    }
    // Percentiles of every fibre over the sets, per posture and load.
    let f_load = fibers.f64s("load_n")?;
    let f_posture = fibers.strings("posture")?;
    let f_structure = fibers.strings("structure")?;
    let f_fiber = fibers.f64s("fiber")?;
    let f_force = fibers.f64s("force_n")?;
    let mut groups: BTreeMap<(String, String, String, u64), Vec<f64>> = BTreeMap::new();
    let mut order: Vec<(String, String, String, u64)> = Vec::new();
    for i in 0..f_force.len() {
        let k = (
            key(f_load[i]),
            f_posture[i].clone(),
            f_structure[i].clone(),
            f_fiber[i] as u64,
        );
        let v = groups.entry(k.clone()).or_default();
        if v.is_empty() {
            order.push(k);
        }
        v.push(f_force[i]);
    }
    // A percentile error names the table and the group.
    let quantiles = |v: &[f64], table: &str, what: String| {
        percentiles(v, &QUANTILES).map_err(|e| format!("{}: {what}: {e}", mc.join(table).display()))
    };
    let mut fiber_rows = Vec::new();
    for k in &order {
        let what = format!("{} fibre {} at {}, {} N", k.2, k.3, k.1, k.0);
        let q = quantiles(&groups[k], "fiber_forces.parquet", what)?;
        fiber_rows.push((k.clone(), q));
    }
    let mut bgroups: BTreeMap<(String, String, String), Vec<f64>> = BTreeMap::new();
    let mut border = Vec::new();
    for i in 0..b_force.len() {
        let k = (key(b_load[i]), b_posture[i].clone(), b_bundle[i].clone());
        let v = bgroups.entry(k.clone()).or_default();
        if v.is_empty() {
            border.push(k);
        }
        v.push(b_force[i]);
    }
    let mut bundle_rows = Vec::new();
    for k in &border {
        let what = format!("bundle {} at {}, {} N", k.2, k.1, k.0);
        let q = quantiles(&bgroups[k], "bundle_means.parquet", what)?;
        bundle_rows.push((k.clone(), q));
    }
    let dir = out.join("stats");
    let stage = StageDir::begin(&dir)?;
    Table::of(&fiber_rows)
        .str("posture", |r| r.0.1.clone())
        .f64("load_n", |r| r.0.0.parse().unwrap_or(f64::NAN))
        .str("structure", |r| r.0.2.clone())
        .u64("fiber", |r| r.0.3)
        .f64("p05_n", |r| r.1[0])
        .f64("median_n", |r| r.1[1])
        .f64("p95_n", |r| r.1[2])
        .write_parquet(&stage.path().join("fiber_percentiles.parquet"))?;
    Table::of(&bundle_rows)
        .str("posture", |r| r.0.1.clone())
        .f64("load_n", |r| r.0.0.parse().unwrap_or(f64::NAN))
        .str("bundle", |r| r.0.2.clone())
        .f64("p05_n", |r| r.1[0])
        .f64("median_n", |r| r.1[1])
        .f64("p95_n", |r| r.1[2])
        .write_parquet(&stage.path().join("bundle_percentiles.parquet"))?;
    extensor_model::files::write_atomically(&stage.path().join("anova.txt"), text.as_bytes())?;
    write_summary(
        &stage.path().join("anova.json"),
        &json!({
            "schema": "extensor-anova/1",
            "response": "mean_force_n",
            "factors": ["bundle", "posture"],
            "percentile_definition": "Hyndman-Fan type 7 (numpy's and R's default): linear interpolation between order statistics at (n - 1) q",
            "rows": rows,
            "dropped_sets": dropped_sets,
            "source": mc.join("bundle_means.parquet").display().to_string(),
            "provenance": Provenance::now(),
        }),
    )?;
    stage.commit()?;
    let postures: Vec<String> = {
        let mut p: Vec<String> = Vec::new();
        for x in &b_posture {
            if !p.contains(x) {
                p.push(x.clone());
            }
        }
        p
    };
    let mut bundle_names: Vec<String> = Vec::new();
    for x in &b_bundle {
        if !bundle_names.contains(x) {
            bundle_names.push(x.clone());
        }
    }
    let figure = figures::fibers::FiberFigure {
        title: format!(
            "Fibre forces over {} parameter sets (median, 5th-95th percentile)",
            b_force.len() / (loads.len() * postures.len() * bundle_names.len()).max(1)
        ),
        postures,
        loads_n: loads.clone(),
        bundles: bundle_names,
        fibers: fiber_rows
            .iter()
            .map(|(k, q)| figures::fibers::FiberStat {
                posture: k.1.clone(),
                load_n: k.0.parse().unwrap_or(f64::NAN),
                structure: k.2.clone(),
                fiber: k.3 as u32,
                p05_n: q[0],
                median_n: q[1],
                p95_n: q[2],
            })
            .collect(),
        bundle_means: bundle_rows
            .iter()
            .map(|(k, q)| figures::fibers::BundleStat {
                posture: k.1.clone(),
                load_n: k.0.parse().unwrap_or(f64::NAN),
                bundle: k.2.clone(),
                p05_n: q[0],
                mean_n: q[1],
                p95_n: q[2],
            })
            .collect(),
    };
    let figdir = out.join("figures");
    std::fs::create_dir_all(&figdir).map_err(|e| format!("{}: {e}", figdir.display()))?;
    figures::fibers::draw(&figdir.join("fiber_forces"), &figure)?;
    Ok(Outcome { anovas, dir })
}

/// Runs `anova`.
pub fn run_anova(a: AnovaArgs) -> CmdResult {
    let (fa, fb) = a
        .factors
        .split_once(',')
        .map(|(x, y)| (x.trim().to_string(), y.trim().to_string()))
        .filter(|(x, y)| !x.is_empty() && !y.is_empty() && !y.contains(','))
        .ok_or_else(|| format!("--factors {:?}: expected two column names, A,B", a.factors))?;
    let name = a.input.display().to_string();
    let (y, fa_v, fb_v) = read_columns(&a.input, &a.response, &fa, &fb)?;
    let fa_ref: Vec<&str> = fa_v.iter().map(String::as_str).collect();
    let fb_ref: Vec<&str> = fb_v.iter().map(String::as_str).collect();
    let anova =
        two_way_anova(&y, &fa_ref, &fb_ref, &fa, &fb).map_err(|e| format!("{name}: {e}"))?;
    println!("{}", format_anova_table(&anova));
    if let Some(out) = &a.json {
        let rows: Vec<_> = anova
            .rows
            .iter()
            .map(|r| json!({"term": r.term, "df": r.df, "sum_sq": r.sum_sq, "mean_sq": r.mean_sq, "f": r.f, "p": r.p}))
            .collect();
        write_summary(out, &serde_json::Value::Array(rows))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A response column and two factor columns.
type Columns = (Vec<f64>, Vec<String>, Vec<String>);

/// Reads the response and two factor columns of a CSV or Parquet file (by extension).
fn read_columns(
    path: &Path,
    response: &str,
    fa: &str,
    fb: &str,
) -> Result<Columns, Box<dyn std::error::Error>> {
    let name = path.display().to_string();
    let parquet = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    if parquet {
        let t = ReadTable::read(path)?;
        let y = t.f64s(response)?;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "{name}: column {response:?}, row {i}: {} is not a finite number",
                y[i]
            )
            .into());
        }
        return Ok((y, t.strings(fa)?, t.strings(fb)?));
    }
    let text = extensor_model::files::text_lf(&crate::paths::read_text(path)?).into_owned();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .clone();
    let col = |c: &str| {
        headers.iter().position(|h| h == c).ok_or_else(|| {
            format!(
                "{name}: no column {c:?} (it has {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (iy, ia, ib) = (col(response)?, col(fa)?, col(fb)?);
    let (mut y, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    for rec in reader.records() {
        let rec = rec.map_err(|e| format!("{name}: {e}"))?;
        let line = rec.position().map_or(0, |p| p.line());
        let v: f64 = rec[iy].parse().map_err(|_| {
            format!(
                "{name}: line {line}, column {response}: {:?} is not a number",
                &rec[iy]
            )
        })?;
        if !v.is_finite() {
            return Err(format!(
                "{name}: line {line}, column {response}: {v} is not a finite number"
            )
            .into());
        }
        for (i, c) in [(ia, fa), (ib, fb)] {
            if rec[i].is_empty() {
                return Err(format!("{name}: line {line}, column {c}: empty factor level").into());
            }
        }
        y.push(v);
        a.push(rec[ia].to_string());
        b.push(rec[ib].to_string());
    }
    if y.is_empty() {
        return Err(format!("{name}: no rows").into());
    }
    Ok((y, a, b))
}
