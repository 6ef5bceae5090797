//! Numbers for people: tick and cell labels, loads and forces.

/// `v` with at most `decimals` decimals and no trailing zeros: 2.90 -> `2.9`, 5 -> `5`.
pub(crate) fn trim_number(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A short number for tick and cell labels: 3 significant digits at most, no trailing zeros;
/// `n/a` for NaN and infinities.
pub fn short_number(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).clamp(0, 4) as usize;
        trim_number(v, decimals)
    }
}

/// A tick label for `v` on an axis spanning `span`: like [`short_number`], but rounding
/// errors around zero (e.g. -1.1e-16) show as `0`.
pub(crate) fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        short_number(v)
    }
}

/// A load (N) for people: `2.9 N`.
pub(crate) fn load_label(load_n: f64) -> String {
    format!("{} N", trim_number(load_n, 2))
}

/// Whether two loads (N) are the same load (within 1e-9 N).
pub(crate) fn same_load(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// The loads (N) a figure shows: the finite `given` ones in their order, or, when there are
/// none, the distinct finite loads of `data` (see [`same_load`]), ascending.
pub(crate) fn figure_loads(given: &[f64], data: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut loads: Vec<f64> = given.iter().copied().filter(|l| l.is_finite()).collect();
    if loads.is_empty() {
        for l in data {
            if l.is_finite() && !loads.iter().any(|x| same_load(*x, l)) {
                loads.push(l);
            }
        }
        loads.sort_by(f64::total_cmp);
    }
    loads
}

/// A force (N) with three significant digits, e.g. `2.90 N`, `0.0412 N`.
pub fn format_force(f: f64) -> String {
    if f == 0.0 {
        return "0 N".into();
    }
    if f.abs() < 1e-3 {
        return format!("{f:.1e} N");
    }
    let digits = (2 - f.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{f:.digits$} N")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(trim_number(2.90, 2), "2.9");
        assert_eq!(load_label(5.9), "5.9 N");
        assert_eq!(short_number(0.123456), "0.123");
        assert_eq!(short_number(-12.34), "-12.3");
        assert_eq!(short_number(f64::NAN), "n/a");
        assert_eq!(tick_label(-1.1e-16, 2.0), "0");
        assert!(same_load(2.9, 2.9 + 1e-12) && !same_load(2.9, 5.9));
    }

    #[test]
    fn figure_loads_are_the_given_ones_or_those_of_the_data() {
        assert_eq!(figure_loads(&[5.9, f64::NAN, 2.9], [1.0]), [5.9, 2.9]);
        let data = [5.9, 2.9, f64::NAN, 5.9 + 1e-12, 2.9];
        assert_eq!(figure_loads(&[f64::NAN], data), [2.9, 5.9]);
    }

    #[test]
    fn forces_have_three_significant_digits() {
        assert_eq!(format_force(2.9), "2.90 N");
        assert_eq!(format_force(0.04123), "0.0412 N");
        assert_eq!(format_force(123.4), "123 N");
        assert_eq!(format_force(0.000973), "9.7e-4 N");
        assert_eq!(format_force(0.0), "0 N");
    }
}
