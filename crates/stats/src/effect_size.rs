//! Effect sizes of the between-subjects two-way ANOVA's terms (those of the
//! repeated-measures ANOVA are in its [`WithinTerm`](crate::WithinTerm)s).
//!
//! Partial η² = SS_T / (SS_T + SS_E). Generalised η² (Olejnik & Algina 2003, Psychological
//! Methods 8(4):434-447) puts in the denominator every source of individual differences
//! and no manipulated effect; in a between-subjects design whose factors are all
//! manipulated that is SS_E alone, so it equals partial η² there. (The repeated-measures
//! design of the same data adds the subjects and every term x subject error instead.)

use crate::anova::{RESIDUAL_TERM, TwoWayAnova};

/// The effect sizes of one term, dimensionless, in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct EffectSize {
    /// The term.
    pub term: String,
    /// Partial η² = SS / (SS + SS_error).
    pub partial_eta_sq: f64,
    /// Generalised η² (equal to partial η² in a between-subjects design of manipulated
    /// factors).
    pub generalized_eta_sq: f64,
}

/// Partial and generalised η² of every tested term of `anova` (A, B, A:B), in its order.
pub fn between_effect_sizes(anova: &TwoWayAnova) -> Vec<EffectSize> {
    let ss_e = anova
        .rows
        .iter()
        .find(|r| r.term == RESIDUAL_TERM && r.f.is_none())
        .map_or(f64::NAN, |r| r.sum_sq);
    anova
        .rows
        .iter()
        .filter(|r| r.f.is_some())
        .map(|r| {
            let eta = r.sum_sq / (r.sum_sq + ss_e);
            EffectSize {
                term: r.term.clone(),
                partial_eta_sq: eta,
                generalized_eta_sq: eta,
            }
        })
        .collect()
}
