//! A lesion against the intact finger, side by side, under the study's loads: the tendon
//! forces on P2 and P3, the joint torques, the moment arms, the feasible sets and the free
//! posture (the deformity) of the intact and the lesioned model in every study posture (`cargo xtask lesion` runs it and
//! writes report.md).
//!
//! - [`compare`](mod@compare): the solves ([`compare()`]) and what they give ([`Comparison`]);
//! - [`free`]: the deformity, the free posture of both models ([`free_postures`]);
//! - [`report`]: the result file ([`LesionReport`], `extensor-lesion-report/1`) and its
//!   report.md text.

pub mod compare;
pub mod free;
pub mod report;

pub use compare::{
    ArmRow, Comparison, LesionError, LesionInputs, PatternRow, Readings, Side, compare,
};
pub use free::{FreeComparison, free_postures};
pub use report::{FeasibleRow, Figures, FreePostureRow, LesionReport};
