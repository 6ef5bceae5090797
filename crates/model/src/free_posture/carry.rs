//! Carrying an equilibrium's node positions from one posture to another: the warm start of
//! the next inner solve.

use nalgebra::Point3;

use crate::skeleton::{Posture, SkeletonPose, SkeletonSpec};

/// Every point of `positions` (global, mm, found at posture `from`) moved rigidly with the
/// bone whose axis segment it is nearest at `from`, to where that bone puts it at `to`. A
/// band lying on P2 stays on P2, so a solve at `to` starts from the shape the last
/// equilibrium had, turned with the bones, rather than from points left behind in space
/// (which a turn of ten degrees would bury inside a phalanx). Points nearest the metacarpal
/// stay where they are (its frame is the global frame).
pub(crate) fn carry_to_posture(
    skeleton: &SkeletonSpec,
    positions: &[Point3<f64>],
    from: Posture,
    to: Posture,
) -> Vec<Point3<f64>> {
    let pf = SkeletonPose::new(skeleton, from);
    let pt = SkeletonPose::new(skeleton, to);
    positions
        .iter()
        .map(|p| {
            let (body, q, _) = pf.nearest_axis(p);
            pt.pose(body) * q
        })
        .collect()
}
