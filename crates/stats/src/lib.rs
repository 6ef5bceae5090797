//! Statistics and planar geometry of the extensor study (no dependency on the model).
//!
//! Pure functions on slices: a two-way ANOVA with interaction for balanced designs (and its
//! table as R prints it), the complete cases that make a design with missing observations
//! balanced again, type-7 percentiles, and the convex hulls, areas and angles of
//! feasible force sets. Nothing here reads files or prints, and nothing panics: bad input is a
//! [`StatsError`] (the geometry functions that return plain values document what they do
//! with degenerate or non-finite input).

pub mod anova;
pub mod complete;
pub mod error;
pub mod hull;
pub mod percentile;
mod r_format;
pub mod table;

pub use anova::{AnovaRow, RESIDUAL_TERM, TwoWayAnova, two_way_anova};
pub use complete::{CompleteCases, complete_cases};
pub use error::StatsError;
pub use hull::{
    Point2, angle_between_deg, convex_hull, hull_contains, polygon_area, try_convex_hull,
};
pub use percentile::{percentile, percentiles};
pub use table::format_anova_table;
