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

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use extensor_montecarlo::BundleMean;
use extensor_stats::{format_anova_table, two_way_anova};
use extensor_study::files::{self, ResultFile};
use extensor_study::stats::{
    DroppedSets, PERCENTILE_DEFINITION, RESPONSE, Source, Statistics, Term, TermRow,
};
use serde::{Deserialize, Serialize};

use super::CmdResult;
use crate::provenance;
use crate::provenance::Provenance;
use crate::stage::StageDir;
use crate::tables::{
    ReadTable, read_bundle_means, read_fiber_forces, write_bundle_percentiles,
    write_fiber_percentiles,
};
use extensor_figures::figures;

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
    /// Also write the table as JSON (`extensor-anova-table/1`: the input, response, factors
    /// and rows {term, df, sum_sq, mean_sq, f, p}).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// DIR/stats/anova.json: every load's ANOVA rows and the sets each left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnovaFile {
    /// `extensor-anova/1`.
    pub schema: String,
    /// The response column (`mean_force_n`, N).
    pub response: String,
    /// The two factors, A and B (`bundle`, `posture`).
    pub factors: Vec<String>,
    /// How the percentiles beside it (the Parquet tables) are defined.
    pub percentile_definition: String,
    /// Every load's rows, the loads in order.
    pub rows: Vec<TermRow>,
    /// The loads whose ANOVA left sets out (each missing a posture).
    pub dropped_sets: Vec<DroppedSets>,
    /// The bundle-means table the ANOVA ran on.
    pub source: String,
    /// How it was made.
    pub provenance: Provenance,
}

impl ResultFile for AnovaFile {
    const SCHEMA: &'static str = "extensor-anova/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// `cargo xtask anova --json FILE`: one table, on a user's columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnovaTableFile {
    /// `extensor-anova-table/1`.
    pub schema: String,
    /// The table it ran on.
    pub input: String,
    /// The response column.
    pub response: String,
    /// The two factor columns, A and B.
    pub factors: Vec<String>,
    /// The rows: A, B, A:B, residual.
    pub rows: Vec<AnovaTableRow>,
}

/// A row of an [`AnovaTableFile`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnovaTableRow {
    /// The term: a factor's name, `A:B`, or `residual`.
    pub term: String,
    /// Degrees of freedom.
    pub df: f64,
    /// Sum of squares (the response's units squared).
    pub sum_sq: f64,
    /// Mean square (the response's units squared).
    pub mean_sq: f64,
    /// F ratio; `null` for the residual.
    pub f: Option<f64>,
    /// p-value; `null` for the residual.
    pub p: Option<f64>,
}

impl ResultFile for AnovaTableFile {
    const SCHEMA: &'static str = "extensor-anova-table/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// What `stats` computed, for reproduce-paper's report.
pub struct Outcome {
    /// The ANOVAs and percentiles.
    pub stats: Statistics,
    /// The folder written.
    pub dir: PathBuf,
}

/// Runs `stats`.
pub fn run(a: StatsArgs) -> CmdResult {
    let o = execute(&a.out)?;
    for l in &o.stats.anovas {
        eprintln!(
            "two-way ANOVA of the bundles' mean forces at {} N:\n{}",
            l.load_n,
            format_anova_table(&l.anova)
        );
    }
    eprintln!("stats: wrote {}", o.dir.display());
    Ok(ExitCode::SUCCESS)
}

/// Computes and writes the statistics of `out`/montecarlo into `out`/stats, and draws
/// `out`/figures/fiber_forces.
pub fn execute(out: &Path) -> Result<Outcome, Box<dyn std::error::Error>> {
    let mc = out.join("montecarlo");
    let bundles = read_bundle_means(&mc.join(Source::BundleMeans.file_name()))?;
    let fibers = read_fiber_forces(&mc.join(Source::FiberForces.file_name()))?;
    let stats = extensor_study::stats::run(&bundles, &fibers)
        .map_err(|e| format!("{}: {e}", mc.join(e.table().file_name()).display()))?;
    for l in &stats.anovas {
        if !l.dropped_sets.is_empty() {
            eprintln!(
                "note: load {} N: the ANOVA leaves out sets {:?}, each missing a posture \
                 (a failed solve)",
                l.load_n, l.dropped_sets
            );
        }
    }
    let dir = out.join("stats");
    let stage = StageDir::begin(&dir)?;
    write_fiber_percentiles(
        &stats.fibers,
        &stage.path().join("fiber_percentiles.parquet"),
    )?;
    write_bundle_percentiles(
        &stats.bundles,
        &stage.path().join("bundle_percentiles.parquet"),
    )?;
    extensor_model::files::write_atomically(
        &stage.path().join("anova.txt"),
        stats.anova_text().as_bytes(),
    )?;
    files::write_result(
        &stage.path().join("anova.json"),
        &AnovaFile {
            schema: AnovaFile::SCHEMA.into(),
            response: RESPONSE.into(),
            factors: Term::FACTORS.map(String::from).to_vec(),
            percentile_definition: PERCENTILE_DEFINITION.into(),
            rows: stats.rows(),
            dropped_sets: stats.dropped_sets(),
            source: mc
                .join(Source::BundleMeans.file_name())
                .display()
                .to_string(),
            provenance: provenance::now(),
        },
    )?;
    stage.commit()?;
    draw_fiber_forces(out, &bundles, &stats)?;
    Ok(Outcome { stats, dir })
}

/// The figure `out`/figures/fiber_forces: every fibre's and bundle's median and 5th-95th
/// percentile band.
fn draw_fiber_forces(
    out: &Path,
    bundles: &[BundleMean],
    stats: &Statistics,
) -> Result<(), Box<dyn std::error::Error>> {
    let loads: Vec<f64> = stats.anovas.iter().map(|l| l.load_n).collect();
    let mut postures: Vec<String> = Vec::new();
    let mut bundle_names: Vec<String> = Vec::new();
    for b in bundles {
        if !postures.contains(&b.posture) {
            postures.push(b.posture.clone());
        }
        if !bundle_names.contains(&b.bundle) {
            bundle_names.push(b.bundle.clone());
        }
    }
    let figure = figures::fibers::FiberFigure {
        title: format!(
            "Fibre forces over {} parameter sets (median, 5th-95th percentile)",
            bundles.len() / (loads.len() * postures.len() * bundle_names.len()).max(1)
        ),
        postures,
        loads_n: loads,
        bundles: bundle_names,
        fibers: stats
            .fibers
            .iter()
            .map(|f| figures::fibers::FiberStat {
                posture: f.posture.clone(),
                load_n: f.load_n,
                structure: f.structure.clone(),
                fiber: f.fiber,
                p05_n: f.p05_n,
                median_n: f.median_n,
                p95_n: f.p95_n,
            })
            .collect(),
        bundle_means: stats
            .bundles
            .iter()
            .map(|b| figures::fibers::BundleStat {
                posture: b.posture.clone(),
                load_n: b.load_n,
                bundle: b.bundle.clone(),
                p05_n: b.p05_n,
                mean_n: b.median_n,
                p95_n: b.p95_n,
            })
            .collect(),
    };
    let figdir = out.join("figures");
    std::fs::create_dir_all(&figdir).map_err(|e| format!("{}: {e}", figdir.display()))?;
    figures::fibers::draw(&figdir.join("fiber_forces"), &figure)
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
        files::write_result(
            out,
            &AnovaTableFile {
                schema: AnovaTableFile::SCHEMA.into(),
                input: name,
                response: a.response.clone(),
                factors: vec![fa, fb],
                rows: anova
                    .rows
                    .iter()
                    .map(|r| AnovaTableRow {
                        term: r.term.clone(),
                        df: r.df,
                        sum_sq: r.sum_sq,
                        mean_sq: r.mean_sq,
                        f: r.f,
                        p: r.p,
                    })
                    .collect(),
            },
        )?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_anova_files_round_trip() {
        let dir = std::env::temp_dir().join(format!("xtask-stats-{}", std::process::id()));
        let file = AnovaFile {
            schema: AnovaFile::SCHEMA.into(),
            response: RESPONSE.into(),
            factors: Term::FACTORS.map(String::from).to_vec(),
            percentile_definition: PERCENTILE_DEFINITION.into(),
            rows: vec![TermRow {
                load_n: 2.9,
                term: Term::Residual,
                df: 12.0,
                sum_sq: 0.5,
                mean_sq: 0.5 / 12.0,
                f: None,
                p: None,
            }],
            dropped_sets: vec![DroppedSets {
                load_n: 2.9,
                sets: vec![3],
            }],
            source: "montecarlo/bundle_means.parquet".into(),
            provenance: Provenance {
                git_revision: "abc".into(),
                command: "xtask stats".into(),
                lesions: Vec::new(),
            },
        };
        files::write_result(&dir.join("anova.json"), &file).unwrap();
        assert_eq!(
            files::read_result::<AnovaFile>(&dir.join("anova.json")).unwrap(),
            file
        );
        let table = AnovaTableFile {
            schema: AnovaTableFile::SCHEMA.into(),
            input: "a.csv".into(),
            response: "y".into(),
            factors: vec!["a".into(), "b".into()],
            rows: vec![AnovaTableRow {
                term: "a:b".into(),
                df: 1.0,
                sum_sq: 2.0,
                mean_sq: 2.0,
                f: Some(3.0),
                p: Some(0.1),
            }],
        };
        files::write_result(&dir.join("table.json"), &table).unwrap();
        assert_eq!(
            files::read_result::<AnovaTableFile>(&dir.join("table.json")).unwrap(),
            table
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
