//! The numbers CI regresses on (`results/golden/*.json`, `extensor-golden/1`): the
//! identified parameters, the ANOVA F values (the study's, and the repeated-measures ones
//! with the sets as subjects) and the feasible-set hull areas, with the
//! tolerances within which a rerun must reproduce them, and the comparison of a rerun with
//! the committed file.
//!
//! The file's keys are written in alphabetical order (the fields below are declared so),
//! which keeps the committed files byte for byte as they were.
//!
//! ```
//! use extensor_study::golden::{Golden, GoldenF, GoldenParameter, compare};
//! use extensor_study::stats::Term;
//!
//! let committed = Golden::new(
//!     "demo",
//!     vec![GoldenParameter { name: "E(x)".into(), standard_error: Some(0.1), value: 90.0 }],
//!     vec![GoldenF { change_per_standard_error: None, df: 3.0, f: 185.0, load_n: 2.9, term: Term::Bundle }],
//!     vec![],
//!     1e-10,
//! );
//! let mut now = committed.clone();
//! assert!(compare(&committed, &now).is_empty());
//! now.anova[0].f *= 1.01;
//! assert_eq!(compare(&committed, &now).len(), 1);
//! ```

use serde::{Deserialize, Serialize};

use crate::files::ResultFile;
use crate::stats::{RmTermRow, Term, TermRow};

/// How many of its standard errors (at the fit, as the golden file records them) an
/// identified parameter may move before the golden check fails, when that is more than its
/// relative bound. On the synthetic target the standard error measures how finely the
/// equilibria's floor resolves a parameter, and a change of the solver's path draws the fit
/// anew from within that floor: the difference of two such fits has a spread of sqrt(2)
/// standard errors, so 5 of them are 3.5 of its SDs (for 7 parameters, odds of 0.3 % that a
/// change of path alone fails). Measured: the Newton shift relaxed by 0.3 instead of 0.1
/// per iteration (and grown 2x instead of 10x) moved its parameters by 0.2-2.0 standard
/// errors, up to 9.5e-4 relative (the terminal tendon's rest length, standard error 5.5e-5
/// mm), and an equivalent reordering of the factor's rows that length by 4e-5 mm. Five
/// standard errors are 2.4e-3 of that length and at most 1.5e-5 of a modulus; a change of
/// the model moves parameters by percent (a percent of that length is 20 standard errors).
pub const PARAMETER_STANDARD_ERRORS: f64 = 5.0;

/// How many identified parameters' standard errors a step of the finite differences behind
/// [`changes_per_standard_error`] is: large enough that each F value and area moves well
/// beyond what the 1e-6 N floor of the solves it comes from moves it (~1e-5 relative for F,
/// ~1e-6 for an area), small enough that it is linear over the step (a few 1e-3 relative).
pub const DIFFERENCE_STEP: f64 = 10.0;

/// Why the tolerances are what they are, as the file records it.
pub const TOLERANCES_WHY: &str = "every stage is deterministic bit for bit on one build; these bounds absorb the solver's 1e-6 N tolerance (a change of convergence path moves forces by ~1e-6 N, areas by ~1e-6 relative, F by up to ~1e-5 at the same parameters, but up to ~2e-4 through the identified parameters it also moves: see results/golden/README.md) and are far below what a change of the model does (percent); a parameter may move by the larger of its relative bound and `parameter_standard_errors` of its standard error at the fit, which on the synthetic target is how finely the solver's floor resolves it, and an F value or a hull area by the larger of its relative bound and `f_parameter_standard_errors` (`area_parameter_standard_errors`) of its `change_per_standard_error` (`tendon_`/`fingertip_change_per_standard_error`), written by --update-golden: the sum over the parameters of |dX/dp| times p's standard error, by forward differences of the Monte Carlo, the statistics and the feasible sets; the most the parameters moving within their own allowance can move it";

/// A golden file: the regression numbers and their tolerances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Golden {
    /// The F values of the study's ANOVA (the residual rows, which have none, left out).
    pub anova: Vec<GoldenF>,
    /// The nominal feasible sets' hull areas.
    pub areas: Vec<GoldenArea>,
    /// The experiment's name.
    pub experiment: String,
    /// The command and revision that wrote the committed file; `None` in a run's own
    /// DIR/golden.json.
    #[serde(default)]
    pub how_made: Option<String>,
    /// The identified parameters.
    pub parameters: Vec<GoldenParameter>,
    /// The F values of the repeated-measures ANOVA with the sets as subjects (each term
    /// against its interaction with the sets; uncorrected F, which the epsilons do not
    /// change). Absent in files from before it was computed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repeated_measures: Vec<GoldenF>,
    /// RMSE of the identification's strains (dimensionless strain).
    pub rmse: f64,
    /// `extensor-golden/1`.
    pub schema: String,
    /// The tolerances.
    pub tolerances: Tolerances,
}

impl ResultFile for Golden {
    const SCHEMA: &'static str = "extensor-golden/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// The tolerances of a golden file (relative bounds are dimensionless; the
/// `*_standard_errors` are counts of standard errors, or of changes per standard error).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// How many of its `change_per_standard_error` a hull area may move.
    #[serde(default)]
    pub area_parameter_standard_errors: f64,
    /// A hull area's relative bound.
    pub area_relative: f64,
    /// How many of its `change_per_standard_error` an F value may move.
    #[serde(default)]
    pub f_parameter_standard_errors: f64,
    /// An F value's relative bound.
    pub f_relative: f64,
    /// A parameter's relative bound.
    pub parameter_relative: f64,
    /// How many of its standard errors a parameter may move.
    #[serde(default)]
    pub parameter_standard_errors: f64,
    /// Why.
    #[serde(default)]
    pub why: String,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            area_parameter_standard_errors: PARAMETER_STANDARD_ERRORS,
            area_relative: 1e-5,
            f_parameter_standard_errors: PARAMETER_STANDARD_ERRORS,
            f_relative: 1e-4,
            parameter_relative: 1e-4,
            parameter_standard_errors: PARAMETER_STANDARD_ERRORS,
            why: TOLERANCES_WHY.into(),
        }
    }
}

/// An identified parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenParameter {
    /// Its name (`E(terminal_tendon)`).
    pub name: String,
    /// Its standard error at the fit, in its unit; `None` without a refinement.
    pub standard_error: Option<f64>,
    /// Its value, in its unit (MPa, mm).
    pub value: f64,
}

/// An F value of the study's ANOVA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenF {
    /// How far it moves when every identified parameter moves by one standard error (see
    /// [`changes_per_standard_error`]); `None` until `--update-golden` writes it.
    #[serde(default)]
    pub change_per_standard_error: Option<f64>,
    /// The term's degrees of freedom.
    pub df: f64,
    /// F.
    pub f: f64,
    /// The load (N).
    pub load_n: f64,
    /// The term.
    pub term: Term,
}

/// A nominal feasible set's hull areas.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenArea {
    /// The fingertip force set's area (N²).
    pub fingertip_area_n2: f64,
    /// Its change per standard error (N²), as [`GoldenF::change_per_standard_error`].
    #[serde(default)]
    pub fingertip_change_per_standard_error: Option<f64>,
    /// The load (N).
    pub load_n: f64,
    /// The model.
    pub model: String,
    /// The posture.
    pub posture: String,
    /// The tendon force set's area (N²).
    pub tendon_area_n2: f64,
    /// Its change per standard error (N²).
    #[serde(default)]
    pub tendon_change_per_standard_error: Option<f64>,
}

/// The repeated-measures ANOVA's terms, as the golden file records them (df is the term's).
pub fn rm_f_rows(rows: &[RmTermRow]) -> Vec<GoldenF> {
    rows.iter()
        .map(|r| GoldenF {
            change_per_standard_error: None,
            df: r.df,
            f: r.f,
            load_n: r.load_n,
            term: r.term,
        })
        .collect()
}

/// The ANOVA rows that have an F value, as the golden file records them.
pub fn f_rows(rows: &[TermRow]) -> Vec<GoldenF> {
    rows.iter()
        .filter_map(|r| {
            Some(GoldenF {
                change_per_standard_error: None,
                df: r.df,
                f: r.f?,
                load_n: r.load_n,
                term: r.term,
            })
        })
        .collect()
}

impl Golden {
    /// A golden record with the default tolerances and no changes per standard error.
    pub fn new(
        experiment: &str,
        parameters: Vec<GoldenParameter>,
        anova: Vec<GoldenF>,
        areas: Vec<GoldenArea>,
        rmse: f64,
    ) -> Golden {
        Golden {
            anova,
            areas,
            experiment: experiment.into(),
            how_made: None,
            parameters,
            repeated_measures: Vec::new(),
            rmse,
            schema: Golden::SCHEMA.into(),
            tolerances: Tolerances::default(),
        }
    }

    /// The record with the repeated-measures F values `rows` (see [`rm_f_rows`]).
    pub fn with_repeated_measures(mut self, rows: Vec<GoldenF>) -> Golden {
        self.repeated_measures = rows;
        self
    }

    /// The numbers the identified parameters move, in order: every F value of the study's
    /// ANOVA, then each hull record's tendon and fingertip areas, then the
    /// repeated-measures F values (last, so that the order of a file without them is
    /// unchanged).
    pub fn parameter_dependent(&self) -> Vec<f64> {
        let mut out: Vec<f64> = self.anova.iter().map(|r| r.f).collect();
        for r in &self.areas {
            out.push(r.tendon_area_n2);
            out.push(r.fingertip_area_n2);
        }
        out.extend(self.repeated_measures.iter().map(|r| r.f));
        out
    }

    /// Records `changes` (in the order of [`Golden::parameter_dependent`]) as each number's
    /// change per standard error; `None`, or too short a list, leaves them `None`.
    pub fn set_changes(&mut self, changes: Option<Vec<f64>>) {
        let mut changes = changes.into_iter().flatten();
        for row in &mut self.anova {
            row.change_per_standard_error = changes.next();
        }
        for row in &mut self.areas {
            row.tendon_change_per_standard_error = changes.next();
            row.fingertip_change_per_standard_error = changes.next();
        }
        for row in &mut self.repeated_measures {
            row.change_per_standard_error = changes.next();
        }
    }

    /// The parameters' values and standard errors, or `None` when some standard error is
    /// missing, zero or not finite (an unrefined identification).
    pub fn values_and_standard_errors(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let x = self.parameters.iter().map(|p| p.value).collect();
        let se: Option<Vec<f64>> = self
            .parameters
            .iter()
            .map(|p| p.standard_error.filter(|s| s.is_finite() && *s > 0.0))
            .collect();
        Some((x, se?))
    }
}

/// How far each number of [`Golden::parameter_dependent`] can move when every parameter
/// moves by one of its standard errors, each in the direction that moves it most: the sum
/// over the parameters of |dX/dp| times p's standard error (linearised; the same box the
/// parameter check allows, scaled). `gradients[i][k]` is dX_k/dp_i (by forward differences
/// of the stages that make X, one rerun per parameter, a step of [`DIFFERENCE_STEP`]
/// standard errors) and `standard_errors[i]` is p_i's. It is that box and not the
/// covariance's ellipsoid (the delta method) because the parameter check accepts every point
/// of the box: any parameters it passes then move each number by at most its allowance (to
/// first order), so the checks cannot disagree about one change of path.
pub fn changes_per_standard_error(gradients: &[Vec<f64>], standard_errors: &[f64]) -> Vec<f64> {
    let n = gradients.first().map_or(0, Vec::len);
    (0..n)
        .map(|k| {
            gradients
                .iter()
                .zip(standard_errors)
                .map(|(g, s)| (g[k] * s).abs())
                .sum()
        })
        .collect()
}

/// The forward differences `(moved - base) / step` of one rerun.
pub fn forward_difference(moved: &[f64], base: &[f64], step: f64) -> Vec<f64> {
    moved
        .iter()
        .zip(base)
        .map(|(x, x0)| (x - x0) / step)
        .collect()
}

/// A number as JSON writes it (`2.9`, `3.0`).
fn js(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| x.to_string())
}

/// The differences between a committed golden record and a rerun's beyond the committed
/// tolerances, one readable line each (empty when the rerun passes).
pub fn compare(committed: &Golden, now: &Golden) -> Vec<String> {
    let tol = &committed.tolerances;
    let mut out = Vec::new();
    let cmp = |out: &mut Vec<String>, what: String, x: f64, y: f64, rel: f64| {
        let d = (x - y).abs() / x.abs().max(1e-12);
        if d.is_nan() || d > rel {
            out.push(format!(
                "  {what}: golden {x:.9e}, now {y:.9e} (relative change {d:.2e}, tolerance {rel:.1e})"
            ));
        }
    };
    // The larger of the relative bound and `per_se` times the change recorded beside the
    // value (none, so 0, in golden files from before they were recorded), relative to it.
    let allowed = |rel: f64, per_se: f64, value: f64, change: Option<f64>| {
        rel.max(per_se * change.unwrap_or(0.0) / value.abs().max(1e-12))
    };
    let count = |what: &str, a: usize, b: usize| {
        (a != b).then(|| format!("  number of {what}: golden {a}, now {b}"))
    };
    out.extend(count(
        "parameters",
        committed.parameters.len(),
        now.parameters.len(),
    ));
    for (g, n) in committed.parameters.iter().zip(&now.parameters) {
        cmp(
            &mut out,
            format!("parameter {:?}", g.name),
            g.value,
            n.value,
            allowed(
                tol.parameter_relative,
                tol.parameter_standard_errors,
                g.value,
                g.standard_error,
            ),
        );
    }
    out.extend(count("ANOVA rows", committed.anova.len(), now.anova.len()));
    for (g, n) in committed.anova.iter().zip(&now.anova) {
        cmp(
            &mut out,
            format!("F of {:?} at {} N", g.term.name(), js(g.load_n)),
            g.f,
            n.f,
            allowed(
                tol.f_relative,
                tol.f_parameter_standard_errors,
                g.f,
                g.change_per_standard_error,
            ),
        );
    }
    out.extend(count(
        "repeated-measures F values",
        committed.repeated_measures.len(),
        now.repeated_measures.len(),
    ));
    for (g, n) in committed
        .repeated_measures
        .iter()
        .zip(&now.repeated_measures)
    {
        cmp(
            &mut out,
            format!(
                "repeated-measures F of {:?} at {} N",
                g.term.name(),
                js(g.load_n)
            ),
            g.f,
            n.f,
            allowed(
                tol.f_relative,
                tol.f_parameter_standard_errors,
                g.f,
                g.change_per_standard_error,
            ),
        );
    }
    out.extend(count(
        "hull records",
        committed.areas.len(),
        now.areas.len(),
    ));
    for (g, n) in committed.areas.iter().zip(&now.areas) {
        let at = format!("{:?} {:?} {} N", g.model, g.posture, js(g.load_n));
        for (key, a, b, change) in [
            (
                "tendon",
                g.tendon_area_n2,
                n.tendon_area_n2,
                g.tendon_change_per_standard_error,
            ),
            (
                "fingertip",
                g.fingertip_area_n2,
                n.fingertip_area_n2,
                g.fingertip_change_per_standard_error,
            ),
        ] {
            cmp(
                &mut out,
                format!("{key} area, {at}"),
                a,
                b,
                allowed(
                    tol.area_relative,
                    tol.area_parameter_standard_errors,
                    a,
                    change,
                ),
            );
        }
    }
    out
}
