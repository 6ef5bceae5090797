//! The bones of the finger, their joints, postures and forward kinematics.

mod bone;
mod joint;
mod kinematics;
mod posture;

pub use bone::{Body, BoneDims, Pulley, SkeletonSpec};
pub use joint::Joint;
pub use kinematics::{JointFrame, Pose, SkeletonPose};
pub use posture::{Posture, PostureFile};
