//! Sample percentiles by linear interpolation between order statistics (Hyndman-Fan type 7).

use crate::error::StatsError;

/// The `q`-quantile of `data` (`q` in [0, 1]; 0.05 for the 5th percentile), in the units of
/// the data.
///
/// Hyndman and Fan's definition 7, the default of numpy (`method="linear"`) and of R's
/// `quantile`: with x_(0) ≤ … ≤ x_(n−1) the sorted data and h = (n − 1) q,
///
/// ```text
/// Q(q) = x_(⌊h⌋) + (h − ⌊h⌋) (x_(⌊h⌋+1) − x_(⌊h⌋))
/// ```
///
/// so Q(0) is the minimum, Q(1) the maximum and Q(0.5) the usual median. The interpolation
/// is evaluated as numpy evaluates it (from the upper order statistic when h − ⌊h⌋ ≥ 0.5),
/// so results agree with numpy to the last bit. (statrs' `quantile` is type 8 and MATLAB's
/// `prctile` type 5: both differ.)
///
/// # Errors
///
/// Empty `data`, a NaN or infinite value in `data` (the error names its index), `q` NaN or
/// outside [0, 1].
pub fn percentile(data: &[f64], q: f64) -> Result<f64, StatsError> {
    let sorted = sorted_finite(data)?;
    quantile_of_sorted(&sorted, q)
}

/// The quantiles `qs` (each in [0, 1]) of `data`, sorting the data once; see [`percentile`]
/// for the definition. Results are in the units of the data, in the order of `qs`.
///
/// # Errors
///
/// As [`percentile`]; the first offending quantile is reported.
pub fn percentiles(data: &[f64], qs: &[f64]) -> Result<Vec<f64>, StatsError> {
    let sorted = sorted_finite(data)?;
    qs.iter().map(|&q| quantile_of_sorted(&sorted, q)).collect()
}

/// A sorted copy of `data`, after checking it is non-empty and finite.
fn sorted_finite(data: &[f64]) -> Result<Vec<f64>, StatsError> {
    if data.is_empty() {
        return Err(StatsError::Empty { what: "the data" });
    }
    if let Some((index, &value)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StatsError::NonFiniteData { index, value });
    }
    let mut sorted = data.to_vec();
    sorted.sort_by(f64::total_cmp);
    Ok(sorted)
}

/// Type-7 quantile of non-empty, sorted, finite data.
fn quantile_of_sorted(sorted: &[f64], q: f64) -> Result<f64, StatsError> {
    if !(0.0..=1.0).contains(&q) {
        return Err(StatsError::QuantileOutOfRange { q });
    }
    let last = sorted.len().saturating_sub(1);
    let h = last as f64 * q;
    let lo = (h.floor() as usize).min(last);
    let hi = (lo + 1).min(last);
    let t = h - lo as f64;
    let (a, b) = (sorted[lo], sorted[hi]);
    let diff = b - a;
    // numpy's _lerp: a + diff t, or b − diff (1 − t) when t ≥ 0.5.
    Ok(if t >= 0.5 {
        b - diff * (1.0 - t)
    } else {
        a + diff * t
    })
}
