//! The study's statistics on a Monte Carlo run: per load, the two-way ANOVA of the bundles'
//! mean forces (bundle x posture with interaction) on the sets observed in every posture of
//! that load, and the 5th, 50th and 95th percentiles of every fibre's and every bundle's
//! force over the sets, per posture and load (Hyndman-Fan type 7, numpy's and R's default).
//!
//! The rows are the Monte Carlo's own ([`BundleMean`], [`FiberForce`]); reading them from
//! the run's tables and writing the results are the runner's.
//!
//! ```
//! use extensor_montecarlo::BundleMean;
//! use extensor_study::stats::{self, Term};
//!
//! // Two bundles x two postures, three sets each: the bundles differ, the postures do not.
//! let mut rows = Vec::new();
//! for set_id in 0..3 {
//!     for (bundle, base) in [("lateral", 1.0), ("medial", 2.0)] {
//!         for posture in ["extension", "flexion"] {
//!             let noise = [0.01, -0.02, 0.015][set_id] * if posture == "flexion" { -1.0 } else { 1.0 };
//!             rows.push(BundleMean {
//!                 set_id,
//!                 posture: posture.into(),
//!                 load_n: 2.9,
//!                 bundle: bundle.into(),
//!                 mean_force_n: base + noise,
//!             });
//!         }
//!     }
//! }
//! let s = stats::run(&rows, &[]).unwrap();
//! let anova = &s.anovas[0];
//! assert_eq!(anova.load_n, 2.9);
//! assert!(anova.row(Term::Bundle).unwrap().f.unwrap() > 1000.0);
//! assert!(anova.row(Term::Posture).unwrap().p.unwrap() > 0.05);
//! assert!(anova.dropped_sets.is_empty());
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;

use extensor_montecarlo::{BundleMean, FiberForce};
use extensor_stats::{
    AnovaRow, StatsError, TwoWayAnova, complete_cases, format_anova_table, percentiles,
    two_way_anova,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The quantiles reported: 5th, 50th and 95th percentile.
pub const QUANTILES: [f64; 3] = [0.05, 0.5, 0.95];

/// The response of the study's ANOVA (the bundle-means table's column, N).
pub const RESPONSE: &str = "mean_force_n";

/// How the percentiles are defined, as the results record it.
pub const PERCENTILE_DEFINITION: &str = "Hyndman-Fan type 7 (numpy's and R's default): linear interpolation between order statistics at (n - 1) q";

/// A term of the study's ANOVA table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Term {
    /// The bundle (factor A).
    #[serde(rename = "bundle")]
    Bundle,
    /// The posture (factor B).
    #[serde(rename = "posture")]
    Posture,
    /// Their interaction.
    #[serde(rename = "bundle:posture")]
    Interaction,
    /// The residual.
    #[serde(rename = "residual")]
    Residual,
}

impl Term {
    /// Every term, in the table's order.
    pub const ALL: [Term; 4] = [
        Term::Bundle,
        Term::Posture,
        Term::Interaction,
        Term::Residual,
    ];
    /// The two factors' names, in the ANOVA's order (A, B).
    pub const FACTORS: [&'static str; 2] = ["bundle", "posture"];

    /// The term's name in tables and files (`bundle`, `posture`, `bundle:posture`,
    /// `residual`).
    pub fn name(self) -> &'static str {
        match self {
            Term::Bundle => "bundle",
            Term::Posture => "posture",
            Term::Interaction => "bundle:posture",
            Term::Residual => extensor_stats::RESIDUAL_TERM,
        }
    }
}

impl std::fmt::Display for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Term {
    type Err = String;

    fn from_str(s: &str) -> Result<Term, String> {
        Term::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| {
                format!(
                    "{s:?} is not an ANOVA term (expected one of {})",
                    Term::ALL.map(Term::name).join(", ")
                )
            })
    }
}

/// One row of a load's ANOVA table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermRow {
    /// The load on each muscle (N).
    pub load_n: f64,
    /// The term.
    pub term: Term,
    /// Degrees of freedom.
    pub df: f64,
    /// Sum of squares (N²).
    pub sum_sq: f64,
    /// Mean square (N²).
    pub mean_sq: f64,
    /// F ratio; `None` for the residual.
    pub f: Option<f64>,
    /// p-value of the F test; `None` for the residual.
    pub p: Option<f64>,
}

/// The ANOVA of one load.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadAnova {
    /// The load on each muscle (N).
    pub load_n: f64,
    /// The table as the statistics crate computed it (rows bundle, posture, bundle:posture,
    /// residual).
    pub anova: TwoWayAnova,
    /// The observations it was computed on.
    pub observations: usize,
    /// The sets left out, each missing a posture (a failed solve), ascending.
    pub dropped_sets: Vec<u64>,
}

impl LoadAnova {
    /// The rows of the table, typed.
    pub fn rows(&self) -> Vec<TermRow> {
        self.anova
            .rows
            .iter()
            .zip(Term::ALL)
            .map(|(r, term)| term_row(self.load_n, term, r))
            .collect()
    }

    /// The row of `term`.
    pub fn row(&self, term: Term) -> Option<&AnovaRow> {
        self.anova.row(term.name())
    }

    /// F of `term` (NaN for the residual or a missing term).
    pub fn f(&self, term: Term) -> f64 {
        self.row(term).and_then(|r| r.f).unwrap_or(f64::NAN)
    }
}

fn term_row(load_n: f64, term: Term, r: &AnovaRow) -> TermRow {
    debug_assert_eq!(r.term, term.name());
    TermRow {
        load_n,
        term,
        df: r.df,
        sum_sq: r.sum_sq,
        mean_sq: r.mean_sq,
        f: r.f,
        p: r.p,
    }
}

/// The sets one load's ANOVA left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DroppedSets {
    /// The load (N).
    pub load_n: f64,
    /// The sets, each missing a posture.
    pub sets: Vec<u64>,
}

/// The percentiles of one fibre's force over the sets, at one posture and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiberPercentiles {
    /// Posture name.
    pub posture: String,
    /// Load on each muscle (N).
    pub load_n: f64,
    /// The bundle (structure).
    pub structure: String,
    /// Fibre number.
    pub fiber: u32,
    /// 5th percentile (N).
    pub p05_n: f64,
    /// Median (N).
    pub median_n: f64,
    /// 95th percentile (N).
    pub p95_n: f64,
}

/// The percentiles of one bundle's mean force over the sets, at one posture and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BundlePercentiles {
    /// Posture name.
    pub posture: String,
    /// Load on each muscle (N).
    pub load_n: f64,
    /// The bundle.
    pub bundle: String,
    /// 5th percentile (N).
    pub p05_n: f64,
    /// Median (N).
    pub median_n: f64,
    /// 95th percentile (N).
    pub p95_n: f64,
}

/// What the statistics stage computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Statistics {
    /// One ANOVA per load, in the order the loads first appear in the bundle means.
    pub anovas: Vec<LoadAnova>,
    /// Every fibre's percentiles, in the order the groups first appear.
    pub fibers: Vec<FiberPercentiles>,
    /// Every bundle's, likewise.
    pub bundles: Vec<BundlePercentiles>,
}

/// Which of the Monte Carlo's tables an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The bundles' mean forces.
    BundleMeans,
    /// The fibres' forces.
    FiberForces,
}

impl Source {
    /// The table's file name in a Monte Carlo folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Source::BundleMeans => "bundle_means.parquet",
            Source::FiberForces => "fiber_forces.parquet",
        }
    }
}

/// What can go wrong in the statistics.
#[derive(Debug, Error)]
pub enum StatsStageError {
    /// The rows of one load do not make an ANOVA.
    #[error("load {load_n} N: {source}")]
    Anova {
        /// The load (N).
        load_n: f64,
        /// What is wrong.
        source: StatsError,
    },
    /// A group's percentiles could not be computed.
    #[error("{group}: {source}")]
    Percentile {
        /// The table.
        table: Source,
        /// The group (`bundle B at POSTURE, LOAD N`).
        group: String,
        /// What is wrong.
        source: StatsError,
    },
}

impl StatsStageError {
    /// The table the error is about.
    pub fn table(&self) -> Source {
        match self {
            StatsStageError::Anova { .. } => Source::BundleMeans,
            StatsStageError::Percentile { table, .. } => *table,
        }
    }
}

/// The values of `v` in order of first appearance.
fn first_seen<T: PartialEq + Clone>(v: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in v {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// The ANOVA of every load of `bundles`, on the sets observed in every bundle x posture
/// cell of that load (a Monte Carlo run that allowed failures lacks the rows of the solves
/// that failed).
pub fn anovas(bundles: &[BundleMean]) -> Result<Vec<LoadAnova>, StatsStageError> {
    let mut out = Vec::new();
    for load in first_seen(bundles.iter().map(|b| b.load_n)) {
        let at_load: Vec<&BundleMean> = bundles.iter().filter(|b| b.load_n == load).collect();
        let sets: Vec<u64> = at_load.iter().map(|b| b.set_id as u64).collect();
        let bundle: Vec<&str> = at_load.iter().map(|b| b.bundle.as_str()).collect();
        let posture: Vec<&str> = at_load.iter().map(|b| b.posture.as_str()).collect();
        let bad = |source| StatsStageError::Anova {
            load_n: load,
            source,
        };
        let complete = complete_cases(&sets, &bundle, &posture).map_err(bad)?;
        let y: Vec<f64> = complete
            .kept
            .iter()
            .map(|&k| at_load[k].mean_force_n)
            .collect();
        let a: Vec<&str> = complete.kept.iter().map(|&k| bundle[k]).collect();
        let b: Vec<&str> = complete.kept.iter().map(|&k| posture[k]).collect();
        let [fa, fb] = Term::FACTORS;
        let anova = two_way_anova(&y, &a, &b, fa, fb).map_err(bad)?;
        out.push(LoadAnova {
            load_n: load,
            anova,
            observations: y.len(),
            dropped_sets: complete.dropped,
        });
    }
    Ok(out)
}

/// Groups `values` by `key`, the groups in order of first appearance.
fn grouped<K: Ord + Clone>(items: impl Iterator<Item = (K, f64)>) -> Vec<(K, Vec<f64>)> {
    let mut groups: BTreeMap<K, Vec<f64>> = BTreeMap::new();
    let mut order = Vec::new();
    for (k, v) in items {
        let g = groups.entry(k.clone()).or_default();
        if g.is_empty() {
            order.push(k);
        }
        g.push(v);
    }
    order
        .into_iter()
        .map(|k| {
            let v = groups.remove(&k).unwrap_or_default();
            (k, v)
        })
        .collect()
}

/// The percentiles of every fibre of `fibers` over the sets, per posture and load.
pub fn fiber_percentiles(fibers: &[FiberForce]) -> Result<Vec<FiberPercentiles>, StatsStageError> {
    // Loads group by their bits: two loads are one group when they are the same number.
    let groups = grouped(fibers.iter().map(|f| {
        let key = (
            f.load_n.to_bits(),
            f.posture.clone(),
            f.structure.clone(),
            f.fiber,
        );
        (key, f.force_n)
    }));
    groups
        .into_iter()
        .map(|((load, posture, structure, fiber), v)| {
            let load_n = f64::from_bits(load);
            let q = percentiles(&v, &QUANTILES).map_err(|source| StatsStageError::Percentile {
                table: Source::FiberForces,
                group: format!("{structure} fibre {fiber} at {posture}, {load_n} N"),
                source,
            })?;
            Ok(FiberPercentiles {
                posture,
                load_n,
                structure,
                fiber,
                p05_n: q[0],
                median_n: q[1],
                p95_n: q[2],
            })
        })
        .collect()
}

/// The percentiles of every bundle's mean force of `bundles` over the sets, per posture and
/// load.
pub fn bundle_percentiles(
    bundles: &[BundleMean],
) -> Result<Vec<BundlePercentiles>, StatsStageError> {
    let groups = grouped(bundles.iter().map(|b| {
        let key = (b.load_n.to_bits(), b.posture.clone(), b.bundle.clone());
        (key, b.mean_force_n)
    }));
    groups
        .into_iter()
        .map(|((load, posture, bundle), v)| {
            let load_n = f64::from_bits(load);
            let q = percentiles(&v, &QUANTILES).map_err(|source| StatsStageError::Percentile {
                table: Source::BundleMeans,
                group: format!("bundle {bundle} at {posture}, {load_n} N"),
                source,
            })?;
            Ok(BundlePercentiles {
                posture,
                load_n,
                bundle,
                p05_n: q[0],
                median_n: q[1],
                p95_n: q[2],
            })
        })
        .collect()
}

/// The statistics of a Monte Carlo run: its bundles' mean forces and its fibres' forces.
pub fn run(bundles: &[BundleMean], fibers: &[FiberForce]) -> Result<Statistics, StatsStageError> {
    Ok(Statistics {
        anovas: anovas(bundles)?,
        fibers: fiber_percentiles(fibers)?,
        bundles: bundle_percentiles(bundles)?,
    })
}

impl Statistics {
    /// Every load's ANOVA rows, the loads in order.
    pub fn rows(&self) -> Vec<TermRow> {
        self.anovas.iter().flat_map(LoadAnova::rows).collect()
    }

    /// The sets each load's ANOVA left out (only the loads that left some out).
    pub fn dropped_sets(&self) -> Vec<DroppedSets> {
        self.anovas
            .iter()
            .filter(|l| !l.dropped_sets.is_empty())
            .map(|l| DroppedSets {
                load_n: l.load_n,
                sets: l.dropped_sets.clone(),
            })
            .collect()
    }

    /// The ANOVA tables laid out like R's `summary(aov(...))`, one paragraph per load.
    pub fn anova_text(&self) -> String {
        let mut text = String::new();
        for l in &self.anovas {
            let left_out = if l.dropped_sets.is_empty() {
                String::new()
            } else {
                format!(
                    " (sets {:?} left out, each missing a posture)",
                    l.dropped_sets
                )
            };
            let _ = writeln!(
                text,
                "Two-way ANOVA of the bundles' mean forces ({RESPONSE} ~ bundle * posture), load {} N, {} observations{left_out}:\n{}",
                l.load_n,
                l.observations,
                format_anova_table(&l.anova)
            );
        }
        text
    }

    /// Each load's F of the bundle, the posture and their interaction, one line:
    /// `2.9 N: F(bundle) 84.0, F(posture) 0.2, F(interaction) 11.1; ...`.
    pub fn f_summary(&self) -> String {
        self.anovas
            .iter()
            .map(|l| {
                format!(
                    "{} N: F(bundle) {:.1}, F(posture) {:.1}, F(interaction) {:.1}",
                    l.load_n,
                    l.f(Term::Bundle),
                    l.f(Term::Posture),
                    l.f(Term::Interaction)
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}
