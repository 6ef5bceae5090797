//! The stats crate's integration tests, linked into one binary (one link step).

mod anova_errors;
mod anova_properties;
mod anova_published;
mod common;
mod hull;
mod percentiles;
