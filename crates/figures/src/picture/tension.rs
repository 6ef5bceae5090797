//! How a string's tension shows: its line width, and whether it counts as slack.

/// Widest line (px at natural size), for the largest tension.
pub(crate) const MAX_WIDTH: u32 = 9;

/// Line width (px at natural size) of an element under tension `t` (N) when the largest is
/// `t_max` (N): 1 px for a slack element, growing with the square root of the tension to
/// [`MAX_WIDTH`] at `t_max` (so that fibres carrying a few percent of the largest tension
/// stay visible).
pub(crate) fn tension_width(t: f64, t_max: f64) -> u32 {
    if !(t > 0.0 && t_max > 0.0) {
        return 1;
    }
    let f = (t / t_max).clamp(0.0, 1.0).sqrt();
    1 + (f * (MAX_WIDTH - 1) as f64).round() as u32
}

/// Tensions below this count as slack (N): the solver's residual tolerance, below which a
/// tension is not resolved.
pub(crate) const SLACK_N: f64 = 1e-6;

/// Whether an element under tension `t` (N) counts as slack (drawn thin and faint).
pub(crate) fn is_slack(t: f64) -> bool {
    t.is_nan() || t < SLACK_N
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_grows_with_tension() {
        assert_eq!(tension_width(0.0, 3.0), 1);
        assert_eq!(tension_width(3.0, 3.0), MAX_WIDTH);
        // A quarter of the largest tension gets half the extra width.
        assert_eq!(tension_width(0.75, 3.0), 1 + (MAX_WIDTH - 1) / 2);
        assert!(tension_width(0.1, 3.0) >= 2);
        assert_eq!(tension_width(1.0, 0.0), 1);
        assert!(is_slack(0.0) && is_slack(1e-12) && !is_slack(0.01));
    }
}
