//! Shared helpers: relative comparisons and the published data sets.

/// Asserts `|actual - expected| <= tol * max(|expected|, tiny)`.
#[track_caller]
pub fn assert_rel(actual: f64, expected: f64, tol: f64, what: &str) {
    let scale = expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        (actual - expected).abs() <= tol * scale,
        "{what}: got {actual:e}, expected {expected:e} (relative error {:e} > {tol:e})",
        (actual - expected).abs() / scale
    );
}

/// R's `warpbreaks` (datasets package, R 4.2.2): number of warp breaks per loom, in the
/// order R stores it — wool A then B, tension L, M, H within each, 9 looms per cell.
pub const WARPBREAKS: [f64; 54] = [
    26.0, 30.0, 54.0, 25.0, 70.0, 52.0, 51.0, 26.0, 67.0, // A L
    18.0, 21.0, 29.0, 17.0, 12.0, 18.0, 35.0, 30.0, 36.0, // A M
    36.0, 21.0, 24.0, 18.0, 10.0, 43.0, 28.0, 15.0, 26.0, // A H
    27.0, 14.0, 29.0, 19.0, 29.0, 31.0, 41.0, 20.0, 44.0, // B L
    42.0, 26.0, 19.0, 16.0, 39.0, 28.0, 21.0, 39.0, 29.0, // B M
    20.0, 21.0, 24.0, 17.0, 13.0, 15.0, 15.0, 16.0, 28.0, // B H
];

/// `wool` and `tension` labels of [`WARPBREAKS`].
pub fn warpbreaks_factors() -> (Vec<&'static str>, Vec<&'static str>) {
    let wool = (0..54).map(|k| if k < 27 { "A" } else { "B" }).collect();
    let tension = (0..54).map(|k| ["L", "M", "H"][(k / 9) % 3]).collect();
    (wool, tension)
}

/// Montgomery, Design and Analysis of Experiments (5th ed. 2001, Example 5.1; Table 5.1):
/// effective life (hours) of batteries by plate material type (1, 2, 3) and temperature
/// (15, 70, 125 °F), 4 batteries per cell; material-major, then temperature.
pub const BATTERY: [f64; 36] = [
    130.0, 155.0, 74.0, 180.0, 34.0, 40.0, 80.0, 75.0, 20.0, 70.0, 82.0, 58.0, // type 1
    150.0, 188.0, 159.0, 126.0, 136.0, 122.0, 106.0, 115.0, 25.0, 70.0, 58.0, 45.0, // type 2
    138.0, 110.0, 168.0, 160.0, 174.0, 120.0, 150.0, 139.0, 96.0, 104.0, 82.0, 60.0, // type 3
];

/// `material` and `temperature` labels of [`BATTERY`].
pub fn battery_factors() -> (Vec<&'static str>, Vec<&'static str>) {
    let material = (0..36).map(|k| ["1", "2", "3"][k / 12]).collect();
    let temperature = (0..36).map(|k| ["15", "70", "125"][(k / 4) % 3]).collect();
    (material, temperature)
}
