//! Statistics and planar geometry of the extensor study (no dependency on the model).
//!
//! Pure functions on slices: a two-way ANOVA with interaction for balanced designs (and its
//! table as R prints it), the complete cases that make a design with missing observations
//! balanced again, a repeated-measures ANOVA with one or two within-subject factors
//! (sphericity tests and corrections, partial and generalised η²), paired contrasts with
//! Holm's correction, the noncentral F distribution and the power and sample size of F
//! tests, type-7 percentiles, and the convex hulls, areas and angles of feasible force sets. Nothing here reads files or prints, and nothing panics: bad input is a
//! [`StatsError`] (the geometry functions that return plain values document what they do
//! with degenerate or non-finite input).
//!
//! # Example
//!
//! A two-way ANOVA with interaction on a balanced table (two bundles x two postures, two
//! observations per cell), printed as R's `summary(aov(y ~ a * b))` prints it:
//!
//! ```
//! use extensor_stats::{format_anova_table, two_way_anova};
//!
//! let force_n = [1.0, 1.2, 2.0, 2.2, 1.1, 1.3, 3.0, 3.2];
//! let bundle = ["lateral", "lateral", "medial", "medial", "lateral", "lateral", "medial", "medial"];
//! let posture = ["extension", "extension", "extension", "extension", "flexion", "flexion", "flexion", "flexion"];
//! let anova = two_way_anova(&force_n, &bundle, &posture, "bundle", "posture")?;
//! let b = anova.row("bundle").expect("the bundle term");
//! // Cell means 1.1, 2.1, 1.2, 3.1 about the grand mean 1.875: the bundle's sum of squares is
//! // 4 x 2 x 0.725^2 = 4.205 on one degree of freedom; the residual's is 4 x 2 x 0.1^2 = 0.08.
//! assert!((b.sum_sq - 4.205).abs() < 1e-12 && b.df == 1.0);
//! assert!((b.f.unwrap() - 4.205 / (0.08 / 4.0)).abs() < 1e-9);
//! println!("{}", format_anova_table(&anova));
//! # Ok::<(), extensor_stats::StatsError>(())
//! ```

pub mod anova;
pub mod complete;
pub mod contrasts;
pub mod effect_size;
mod error;
mod hull;
pub mod noncentral_f;
mod percentile;
pub mod power;
mod r_format;
pub mod rm_anova;
mod rm_table;
mod table;
pub mod within;

pub use anova::{AnovaRow, RESIDUAL_TERM, TwoWayAnova, two_way_anova};
pub use complete::{CompleteCases, complete_cases};
pub use error::StatsError;
pub use hull::{
    Point2, angle_between_deg, convex_hull, hull_contains, polygon_area, try_convex_hull,
};
pub use percentile::{percentile, percentiles};
pub use table::format_anova_table;

pub use contrasts::{PairedContrast, holm, paired_contrasts};
pub use effect_size::{EffectSize, between_effect_sizes};
pub use noncentral_f::{noncentral_f_cdf, noncentral_f_sf};
pub use power::{SetsNeeded, TermSizing, f_test_power, noncentrality_per_subject, sets_needed};
pub use rm_anova::{
    Mauchly, RepeatedMeasuresAnova, Sphericity, WithinTerm, anova_of_table, repeated_measures_anova,
};
pub use rm_table::{format_rm_anova, format_rm_strata};
pub use within::WithinTable;
