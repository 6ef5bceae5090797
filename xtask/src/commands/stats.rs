//! `cargo xtask stats`: the study's statistics on a Monte Carlo run, and `cargo xtask
//! anova` on any table a user brings.
//!
//! `stats` reads DIR/montecarlo and writes DIR/stats/ (complete or not at all): anova.json
//! (per load, the two-way ANOVA of the bundles' mean forces, bundle x posture with
//! interaction: rows `{load_n, term, df, sum_sq, mean_sq, f, p}`, on the sets observed in
//! every posture of that load, `dropped_sets` naming the others), anova.txt (the same laid
//! out like R's `summary(aov(...))`), fiber_percentiles.parquet (5th, 50th and 95th
//! percentile of every fibre's force over the sets, per posture and load, type 7 as numpy's
//! and R's defaults) and bundle_percentiles.parquet (the same for the bundles' means);
//! repeated_measures.json and .txt (the same bundle means with the sets as subjects: per
//! load and term the repeated-measures F, its sphericity tests and corrections, effect sizes
//! of both designs, the Holm-corrected paired contrasts and the sets each conclusion needs);
//! and the figure DIR/figures/fiber_forces. The `anova` command is in [`super::anova`].

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use extensor_montecarlo::BundleMean;
use extensor_stats::format_anova_table;
use extensor_study::files::{self, ResultFile};
use extensor_study::stats::{
    CONTRAST_LEVEL, ContrastRow, DroppedSets, EffectRow, PERCENTILE_DEFINITION, RESPONSE,
    RmTermRow, SIZING_ALPHA, SIZING_POWER, SUBJECT, Source, Statistics, SubjectRow, Term, TermRow,
    TermSets,
};
use serde::{Deserialize, Serialize};

use super::CmdResult;
pub use super::anova::{AnovaArgs, run_anova};
use crate::provenance;
use crate::provenance::Provenance;
use crate::stage::StageDir;
use crate::tables::{
    read_bundle_means, read_fiber_forces, write_bundle_percentiles, write_fiber_percentiles,
};
use extensor_figures::figures;

/// Arguments of `cargo xtask stats`.
#[derive(Args, Clone)]
pub struct StatsArgs {
    /// The results folder: reads DIR/montecarlo, writes DIR/stats.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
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

/// DIR/stats/repeated_measures.json: the bundle means with the sets as subjects, per load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RepeatedMeasuresFile {
    /// `extensor-rm-anova/1`.
    pub schema: String,
    /// The response column (`mean_force_n`, N).
    pub response: String,
    /// The subject column (`set`).
    pub subject: String,
    /// The within-subject factors (`bundle`, `posture`).
    pub factors: Vec<String>,
    /// How the epsilons, Mauchly's p, the effect sizes and the contrasts are defined.
    pub definitions: String,
    /// The significance level the sizing uses.
    pub sizing_alpha: f64,
    /// The power the sizing asks for.
    pub sizing_power: f64,
    /// The confidence level of the contrasts' intervals.
    pub contrast_level: f64,
    /// Every load's within-subject terms.
    pub terms: Vec<RmTermRow>,
    /// Every load's subject stratum.
    pub subjects: Vec<SubjectRow>,
    /// The study's (between-subjects) ANOVA's effect sizes.
    pub between_effects: Vec<EffectRow>,
    /// Every load's paired contrasts.
    pub contrasts: Vec<ContrastRow>,
    /// The sets each term's conclusion needs, both designs.
    pub sizing: Vec<TermSets>,
    /// The loads whose sets were left out (each missing a posture).
    pub dropped_sets: Vec<DroppedSets>,
    /// The bundle-means table it ran on.
    pub source: String,
    /// How it was made.
    pub provenance: Provenance,
}

impl ResultFile for RepeatedMeasuresFile {
    const SCHEMA: &'static str = "extensor-rm-anova/1";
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
    eprint!("{}", o.stats.repeated_text());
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
    extensor_model::files::write_atomically(
        &stage.path().join("repeated_measures.txt"),
        stats.repeated_text().as_bytes(),
    )?;
    files::write_result(
        &stage.path().join("repeated_measures.json"),
        &RepeatedMeasuresFile {
            schema: RepeatedMeasuresFile::SCHEMA.into(),
            response: RESPONSE.into(),
            subject: SUBJECT.into(),
            factors: Term::FACTORS.map(String::from).to_vec(),
            definitions: extensor_study::anova_table::RM_DEFINITIONS.into(),
            sizing_alpha: SIZING_ALPHA,
            sizing_power: SIZING_POWER,
            contrast_level: CONTRAST_LEVEL,
            terms: stats.repeated_rows(),
            subjects: stats.subject_rows(),
            between_effects: stats.effect_rows(),
            contrasts: stats.contrast_rows(),
            sizing: stats.sizing_rows(),
            dropped_sets: stats.dropped_sets(),
            source: mc
                .join(Source::BundleMeans.file_name())
                .display()
                .to_string(),
            provenance: provenance::now(),
        },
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

#[cfg(test)]
mod tests {
    use super::*;
    use extensor_study::anova_table::{AnovaTableFile, AnovaTableRow};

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
                partial_eta_sq: Some(0.2),
                generalized_eta_sq: Some(0.2),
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
