//! How reliably the solver finds the equilibria of random parameter sets: sets drawn inside
//! the Monte Carlo experiment's ranges and, optionally, inside ranges some times wider, each
//! solved in the experiment's postures under its loads exactly as the Monte Carlo solves
//! them (`extensor_montecarlo::Study::run_set`).

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};

use extensor_model::Start;
use extensor_model::scene::Scene;
use extensor_montecarlo::{MonteCarloError, Ranges, Study};
use extensor_stats::percentiles;
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::feasible::GeometryRule;
use crate::files::ResultFile;
use crate::progress::Progress;

/// The study: how many sets per range and how much wider the second range is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessExperiment {
    /// Parameter sets per range (1 to `extensor_montecarlo::experiment::MAX_SETS`).
    pub sets: usize,
    /// How much wider the second range is than the Monte Carlo experiment's (0: no second
    /// range; else 1 to 10).
    pub wide: f64,
}

impl RobustnessExperiment {
    /// Checks the values; errors name the key.
    pub fn check(&self) -> Result<(), RobustnessError> {
        let max = extensor_montecarlo::experiment::MAX_SETS;
        if self.sets == 0 || self.sets > max {
            return Err(RobustnessError::Experiment {
                key: "sets".into(),
                message: format!("must be between 1 and {max}, is {}", self.sets),
            });
        }
        let w = self.wide;
        if !(w.is_finite() && (w == 0.0 || w >= 1.0) && w <= 10.0) {
            return Err(RobustnessError::Experiment {
                key: "wide".into(),
                message: format!("must be 0 (none) or between 1 and 10, is {w}"),
            });
        }
        Ok(())
    }
}

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum RobustnessError {
    /// A value of the experiment is wrong.
    #[error("{key}: {message}")]
    Experiment {
        /// The key (`sets`, `wide`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The wider ranges could not be set up.
    #[error(transparent)]
    MonteCarlo(#[from] MonteCarloError),
}

/// Which range a set was drawn in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RangeName {
    /// The Monte Carlo experiment's ranges: `study`.
    Study,
    /// Those ranges this many times wider: `2x wider`.
    Wider(f64),
}

impl fmt::Display for RangeName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RangeName::Study => f.write_str("study"),
            RangeName::Wider(w) => write!(f, "{w}x wider"),
        }
    }
}

impl FromStr for RangeName {
    type Err = String;

    fn from_str(s: &str) -> Result<RangeName, String> {
        if s == "study" {
            return Ok(RangeName::Study);
        }
        s.strip_suffix("x wider")
            .and_then(|w| w.parse().ok())
            .map(RangeName::Wider)
            .ok_or_else(|| format!("{s:?} is not a range (`study` or `Wx wider`)"))
    }
}

impl Serialize for RangeName {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for RangeName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RangeName, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// One solve's row of the solves table.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveRow {
    /// The range.
    pub range: RangeName,
    /// The set.
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Whether it converged.
    pub converged: bool,
    /// Newton iterations (0 when it failed).
    pub iterations: usize,
    /// Final residual force (N); NaN when it failed.
    pub max_residual_n: f64,
    /// Whether the equilibrium is stable (`None` when not checked or failed).
    pub stable: Option<bool>,
    /// Where the solve started: the set's drape (the rule) or the fallback; `None` when it
    /// failed.
    pub start: Option<Start>,
    /// Why it failed (`None` when it converged).
    pub reason: Option<String>,
}

/// A set whose draws make an impossible finger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Refused {
    /// The set.
    pub set_id: usize,
    /// Why.
    pub reason: String,
}

/// A solve that failed, with its scene to save and rerun.
#[derive(Debug, Clone)]
pub struct FailedSolve {
    /// The set.
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Why.
    pub reason: String,
    /// The scene (its positions the drape).
    pub scene: Box<Scene>,
    /// Where the runner saves it, relative to the stage folder
    /// (`failed/RANGE_set-K_POSTURE_LOADN.json`).
    pub file: String,
}

/// One range's results.
#[derive(Debug, Clone)]
pub struct RangeResult {
    /// The range.
    pub range: RangeName,
    /// Its ranges.
    pub ranges: Ranges,
    /// Sets drawn.
    pub sets: usize,
    /// Sets refused as impossible fingers.
    pub refused: Vec<Refused>,
    /// One row per solve, set by set.
    pub solves: Vec<SolveRow>,
    /// The solves that failed.
    pub failures: Vec<FailedSolve>,
}

impl RangeResult {
    /// Iterations of the converged solves.
    pub fn iterations(&self) -> Vec<f64> {
        self.converged().map(|r| r.iterations as f64).collect()
    }

    /// Final residuals of the converged solves (N).
    pub fn residuals(&self) -> Vec<f64> {
        self.converged().map(|r| r.max_residual_n).collect()
    }

    fn converged(&self) -> impl Iterator<Item = &SolveRow> {
        self.solves.iter().filter(|r| r.converged)
    }

    /// The summary of this range.
    pub fn summary(&self) -> RangeSummary {
        let iterations = self.iterations();
        let q = percentiles(&iterations, &[0.5, 0.9, 0.99, 1.0]).unwrap_or_default();
        RangeSummary {
            range: self.range,
            ranges: self.ranges.clone(),
            sets: self.sets,
            refused: self.refused.clone(),
            converged: iterations.len(),
            failed: self.failures.len(),
            iterations: Iterations {
                mean: iterations.iter().sum::<f64>() / iterations.len().max(1) as f64,
                median: q.first().copied(),
                p90: q.get(1).copied(),
                p99: q.get(2).copied(),
                max: q.get(3).copied(),
            },
            worst_residual_n: self.residuals().into_iter().fold(0.0, f64::max),
            unstable: self
                .solves
                .iter()
                .filter(|r| r.stable == Some(false))
                .count(),
            from_fallback: self
                .solves
                .iter()
                .filter(|r| r.start == Some(Start::Given))
                .count(),
            failures: self
                .failures
                .iter()
                .map(|f| FailureRecord {
                    set_id: f.set_id,
                    posture: f.posture.clone(),
                    load_n: f.load_n,
                    reason: f.reason.clone(),
                    scene: f.file.clone(),
                })
                .collect(),
        }
    }
}

/// Newton iterations of a range's converged solves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iterations {
    /// Mean (0 without solves).
    pub mean: f64,
    /// Median (`None` without solves).
    pub median: Option<f64>,
    /// 90th percentile.
    pub p90: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// The most.
    pub max: Option<f64>,
}

/// A failed solve as the summary records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureRecord {
    /// The set.
    pub set_id: usize,
    /// Posture name.
    pub posture: String,
    /// Load (N).
    pub load_n: f64,
    /// Why.
    pub reason: String,
    /// Its scene file, relative to the stage folder.
    pub scene: String,
}

/// One range's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSummary {
    /// The range.
    pub range: RangeName,
    /// Its ranges.
    pub ranges: Ranges,
    /// Sets drawn.
    pub sets: usize,
    /// Sets refused as impossible fingers.
    pub refused: Vec<Refused>,
    /// Solves that converged.
    pub converged: usize,
    /// Solves that failed.
    pub failed: usize,
    /// Newton iterations of the converged solves.
    pub iterations: Iterations,
    /// The worst final residual of a converged solve (N).
    pub worst_residual_n: f64,
    /// Converged solves that are not minima.
    pub unstable: usize,
    /// Converged solves that started from the fallback (the nominal solution carried over).
    pub from_fallback: usize,
    /// Every failed solve.
    pub failures: Vec<FailureRecord>,
}

/// The robustness summary file (`robustness/summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessSummary {
    /// `extensor-robustness/1`.
    pub schema: String,
    /// Sets per range.
    pub sets_per_range: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// Posture names.
    pub postures: Vec<String>,
    /// Loads (N).
    pub loads_n: Vec<f64>,
    /// Per range, its summary.
    pub groups: Vec<RangeSummary>,
    /// How each set's model follows its bones.
    pub geometry: GeometryRule,
    /// The input files (role, path, SHA-256) as the runner records them.
    pub inputs: Vec<crate::files::InputFile>,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// The runner's record of the code revision and command.
    pub provenance: crate::files::Provenance,
}

impl ResultFile for RobustnessSummary {
    const SCHEMA: &'static str = "extensor-robustness/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// What [`robustness`] computes.
#[derive(Debug, Clone)]
pub struct Robustness {
    /// Sets per range.
    pub sets_per_range: usize,
    /// The seed.
    pub seed: u64,
    /// Posture names.
    pub postures: Vec<String>,
    /// Loads (N).
    pub loads_n: Vec<f64>,
    /// How each set's model follows its bones.
    pub geometry: GeometryRule,
    /// Per range, its results.
    pub ranges: Vec<RangeResult>,
}

impl Robustness {
    /// The summary file, with the runner's `inputs`, wall time (s) and `provenance`.
    pub fn summary(
        &self,
        inputs: Vec<crate::files::InputFile>,
        wall_s: f64,
        provenance: crate::files::Provenance,
    ) -> RobustnessSummary {
        RobustnessSummary {
            schema: RobustnessSummary::SCHEMA.into(),
            sets_per_range: self.sets_per_range,
            seed: self.seed,
            postures: self.postures.clone(),
            loads_n: self.loads_n.clone(),
            groups: self.ranges.iter().map(RangeResult::summary).collect(),
            geometry: self.geometry,
            inputs,
            wall_s,
            provenance,
        }
    }

    /// Every solve's row, range by range.
    pub fn solve_rows(&self) -> Vec<&SolveRow> {
        self.ranges.iter().flat_map(|r| &r.solves).collect()
    }
}

/// The ranges of `study` (its Monte Carlo experiment's sets and seed, `exp.sets` sets
/// each): the study's own and, unless `exp.wide` is 0, those `exp.wide` times wider.
fn ranges(
    study: &Study,
    exp: &RobustnessExperiment,
) -> Result<Vec<(RangeName, Study)>, RobustnessError> {
    let mut out = vec![(RangeName::Study, study.clone())];
    if exp.wide > 0.0 {
        let mut wide = study.clone();
        let r = &mut wide.experiment.ranges;
        r.youngs_modulus_mpa *= exp.wide;
        r.rest_length_mm *= exp.wide;
        r.bone_length_mm *= exp.wide;
        r.bone_radius_mm *= exp.wide;
        wide.perturbables =
            extensor_montecarlo::perturb::perturbables(&wide.experiment, &wide.base_model)?;
        out.push((RangeName::Wider(exp.wide), wide));
    }
    Ok(out)
}

/// Solves `exp.sets` sets of `study` in each range, in parallel over the sets; progress
/// counts sets over every range.
pub fn robustness(
    study: &Study,
    exp: &RobustnessExperiment,
    progress: Progress,
) -> Result<Robustness, RobustnessError> {
    exp.check()?;
    let ranges = ranges(study, exp)?;
    let total = exp.sets * ranges.len();
    let done = AtomicUsize::new(0);
    let mut out = Vec::new();
    for (name, study) in &ranges {
        let results: Vec<(usize, Result<_, MonteCarloError>)> = (0..exp.sets)
            .into_par_iter()
            .map_init(
                || None,
                |solver, k| {
                    let r = study.run_set(k, solver);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    (k, r)
                },
            )
            .collect();
        out.push(range_result(*name, study, results));
    }
    Ok(Robustness {
        sets_per_range: exp.sets,
        seed: study.experiment.seed,
        postures: study.experiment.postures.clone(),
        loads_n: study.experiment.loads_n.clone(),
        geometry: (&study.geometry).into(),
        ranges: out,
    })
}

/// One range's rows, refusals and failures from its sets' results.
fn range_result(
    name: RangeName,
    study: &Study,
    results: Vec<(
        usize,
        Result<extensor_montecarlo::SetResult, MonteCarloError>,
    )>,
) -> RangeResult {
    let mut out = RangeResult {
        range: name,
        ranges: study.experiment.ranges.clone(),
        sets: results.len(),
        refused: Vec::new(),
        solves: Vec::new(),
        failures: Vec::new(),
    };
    for (k, r) in results {
        let set = match r {
            Err(e) => {
                out.refused.push(Refused {
                    set_id: k,
                    reason: e.to_string(),
                });
                continue;
            }
            Ok(set) => set,
        };
        for s in &set.stats {
            out.solves.push(SolveRow {
                range: name,
                set_id: k,
                posture: s.posture.clone(),
                load_n: s.load_n,
                converged: true,
                iterations: s.iterations,
                max_residual_n: s.max_residual_n,
                stable: s.stable,
                start: Some(s.start),
                reason: None,
            });
        }
        for f in set.failures {
            out.solves.push(SolveRow {
                range: name,
                set_id: k,
                posture: f.posture.clone(),
                load_n: f.load_n,
                converged: false,
                iterations: 0,
                max_residual_n: f64::NAN,
                stable: None,
                start: None,
                reason: Some(f.reason.clone()),
            });
            let file = format!(
                "failed/{}_set-{}_{}_{}N.json",
                name.to_string().replace(' ', "_"),
                f.set_id,
                f.posture,
                f.load_n
            );
            out.failures.push(FailedSolve {
                set_id: k,
                posture: f.posture,
                load_n: f.load_n,
                reason: f.reason,
                scene: f.scene,
                file,
            });
        }
    }
    out
}
