//! R's rules for printing numbers (`format`, `zapsmall`, `round`, `format.pval`), ported from
//! R 4.2's `formatReal` (src/main/format.c) and base R, so tables read as R prints them.

/// The largest power of ten R keeps exact in its table (`KP_MAX` in format.c).
const KP_MAX: i32 = 22;

/// What R's `scientific()` finds for a finite number at `digits` significant digits:
/// (negative, decimal exponent after rounding, significant digits needed, rounding widens).
fn scientific(x: f64, digits: usize) -> (bool, i32, usize, bool) {
    if x == 0.0 {
        return (false, 0, 1, false);
    }
    let r = x.abs();
    let s = format!("{:.*e}", digits.saturating_sub(1), r);
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let kpower: i32 = exponent.parse().unwrap_or(0);
    let mantissa_digits: Vec<u8> = mantissa.bytes().filter(u8::is_ascii_digit).collect();
    let trailing_zeros = mantissa_digits
        .iter()
        .rev()
        .take_while(|&&d| d == b'0')
        .count();
    let nsig = mantissa_digits.len().saturating_sub(trailing_zeros).max(1);
    let rgt = (digits as i32 - kpower).clamp(0, KP_MAX);
    let fuzz = 0.5 / 10f64.powi(rgt);
    let widens = kpower > 0 && kpower <= KP_MAX && r < 10f64.powi(kpower) - fuzz;
    (x < 0.0, kpower, nsig, widens)
}

/// R's `format(x, digits = digits)` of a numeric vector (`None` = `NA`): one common fixed or
/// scientific layout, every string right-justified to the common width.
pub(crate) fn format_real(xs: &[Option<f64>], digits: usize) -> Vec<String> {
    let digits = digits.max(1);
    let mut any_finite = false;
    let mut neg = false;
    let (mut rgt, mut mxl, mut mxsl, mut mxns) = (i32::MIN, i32::MIN, i32::MIN, 0usize);
    let (mut mxe, mut mne) = (i32::MIN, i32::MAX);
    for x in xs.iter().flatten().filter(|x| x.is_finite()) {
        any_finite = true;
        let (neg_i, kpower, nsig, widens) = scientific(*x, digits);
        let left = kpower + 1 - i32::from(widens);
        let sleft = i32::from(neg_i) + left.max(1);
        rgt = rgt.max(nsig as i32 - left);
        mxl = mxl.max(left);
        mxsl = mxsl.max(sleft);
        mxns = mxns.max(nsig);
        mxe = mxe.max(kpower);
        mne = mne.min(kpower);
        neg |= neg_i;
    }
    // (fixed?, decimals, width)
    let (fixed, decimals, mut width) = if any_finite {
        if mxl < 0 {
            mxsl = 1 + i32::from(neg);
        }
        let rgt = rgt.max(0);
        let w_fixed = mxsl + rgt + i32::from(rgt != 0);
        let e = if mxe >= 100 || mne <= -99 { 2 } else { 1 };
        let d = mxns as i32 - 1;
        let w_sci = i32::from(neg) + i32::from(d > 0) + d + 4 + e;
        if w_fixed <= w_sci {
            (true, rgt as usize, w_fixed as usize)
        } else {
            (false, d as usize, w_sci as usize)
        }
    } else {
        (true, 0, 0)
    };
    let strings: Vec<String> = xs
        .iter()
        .map(|x| match x {
            None => "NA".to_owned(),
            Some(x) if x.is_nan() => "NaN".to_owned(),
            Some(x) if x.is_infinite() => if *x > 0.0 { "Inf" } else { "-Inf" }.to_owned(),
            Some(x) if fixed => format!("{x:.decimals$}"),
            Some(x) => sci(*x, decimals),
        })
        .collect();
    width = width.max(strings.iter().map(String::len).max().unwrap_or(0));
    strings
        .into_iter()
        .map(|s| format!("{s:>width$}"))
        .collect()
}

/// C's `%.{decimals}e`: mantissa, `e`, sign, at least two exponent digits.
fn sci(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$e}");
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let sign = if exponent < 0 { '-' } else { '+' };
    format!("{mantissa}e{sign}{:02}", exponent.abs())
}

/// R's `round(x, digits)` for an integer number of decimals (R returns `x` past 308).
pub(crate) fn round(x: f64, digits: i32) -> f64 {
    if !x.is_finite() || x == 0.0 || digits > 308 {
        return x;
    }
    if digits >= 0 {
        format!("{x:.*}", digits as usize).parse().unwrap_or(x)
    } else {
        let scale = 10f64.powi(-digits);
        (x / scale).round() * scale
    }
}

/// R's `zapsmall(x, digits)`: round to `digits` significant digits of the largest `|x|`.
pub(crate) fn zapsmall(xs: &[f64], digits: usize) -> Vec<f64> {
    let mx = xs
        .iter()
        .filter(|x| !x.is_nan())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let d = if mx > 0.0 {
        (digits as f64 - mx.log10()).max(0.0)
    } else {
        digits as f64
    };
    // R's round() takes the nearest integer of a fractional `digits`.
    let d = (d + 0.5).floor().min(1000.0) as i32;
    xs.iter().map(|&x| round(x, d)).collect()
}

/// R's `format.pval(pv, digits, eps)` for p-values that are not `NA`.
pub(crate) fn format_pval(pv: &[f64], digits: usize, eps: f64) -> Vec<String> {
    let mut out = vec![String::new(); pv.len()];
    let groups: [Vec<usize>; 2] = {
        let rest: Vec<usize> = (0..pv.len()).filter(|&i| pv[i] >= eps).collect();
        let fixp = |i: &usize| {
            let p = pv[*i];
            let expo = (if p > 0.0 { p } else { 1e-50 }).log10().floor();
            expo >= -3.0 || (expo == -4.0 && digits > 1)
        };
        let (fixed, other): (Vec<usize>, Vec<usize>) = rest.into_iter().partition(fixp);
        [fixed, other]
    };
    for group in &groups {
        let values: Vec<Option<f64>> = group.iter().map(|&i| Some(pv[i])).collect();
        for (&i, s) in group.iter().zip(format_real(&values, digits)) {
            out[i] = s;
        }
    }
    let tiny: Vec<usize> = (0..pv.len()).filter(|&i| pv[i] < eps).collect();
    if !tiny.is_empty() {
        let mut d = digits.saturating_sub(2).max(1);
        let sep = if groups.iter().all(Vec::is_empty) {
            if d == 1 { "" } else { " " }
        } else {
            let nc = groups
                .iter()
                .flatten()
                .map(|&i| out[i].len())
                .max()
                .unwrap_or(0);
            if d > 1 && d + 6 > nc {
                d = nc.saturating_sub(7).max(1);
            }
            if d == 1 && nc <= 6 { "" } else { " " }
        };
        let bound = format_real(&[Some(eps)], d).concat();
        for i in tiny {
            out[i] = format!("<{sep}{bound}");
        }
    }
    out
}

/// R's significance stars (`symnum` with cut points 0, 0.001, 0.01, 0.05, 0.1, 1, intervals
/// closed on the right).
pub(crate) fn stars(p: f64) -> &'static str {
    if p <= 0.001 {
        "***"
    } else if p <= 0.01 {
        "**"
    } else if p <= 0.05 {
        "*"
    } else if p <= 0.1 {
        "."
    } else {
        " "
    }
}

#[cfg(test)]
mod tests {
    //! Expected strings printed by R 4.2.2 (Debian r-base-core) for the same calls.
    use super::*;

    fn f(xs: &[f64], digits: usize) -> Vec<String> {
        format_real(&xs.iter().map(|&x| Some(x)).collect::<Vec<_>>(), digits)
    }

    #[test]
    fn format_matches_r() {
        // format(c(450.6667, 1017.1296, 501.3889, 119.6898), digits = 4)
        assert_eq!(
            f(&[450.6667, 1017.1296, 501.3889, 119.6898], 4),
            [" 450.7", "1017.1", " 501.4", " 119.7"]
        );
        // format(c(1e-10, 0.05), digits = 3)
        assert_eq!(f(&[1e-10, 0.05], 3), ["1e-10", "5e-02"]);
        // format(c(123456789, 1.5), digits = 4)
        assert_eq!(f(&[123456789.0, 1.5], 4), ["1.235e+08", "1.500e+00"]);
        // format(c(99999.5, 1.5), digits = 4)
        assert_eq!(f(&[99999.5, 1.5], 4), ["1.0e+05", "1.5e+00"]);
        // format(c(NA, 3.5, 12), digits = 4)
        assert_eq!(
            format_real(&[None, Some(3.5), Some(12.0)], 4),
            ["  NA", " 3.5", "12.0"]
        );
        // format(c(1, 2, 2, 48), digits = 4)
        assert_eq!(f(&[1.0, 2.0, 2.0, 48.0], 4), [" 1", " 2", " 2", "48"]);
        // format(c(-1.5, 22.25, 0.001), digits = 3)
        assert_eq!(f(&[-1.5, 22.25, 0.001], 3), ["-1.500", "22.250", " 0.001"]);
        // format(c(9996, 1), digits = 3): fixed keeps 9996 although 3 digits round it up
        assert_eq!(f(&[9996.0, 1.0], 3), ["9996", "   1"]);
        // format(c(0.00012345, 123), digits = 4)
        assert_eq!(f(&[0.00012345, 123.0], 4), ["1.234e-04", "1.230e+02"]);
        // format(c(1e100, 1), digits = 4): a three-digit exponent widens the column
        assert_eq!(f(&[1e100, 1.0], 4), ["1e+100", " 1e+00"]);
        // format(0, digits = 4); format(c(-0.5, 1e-20), digits = 4)
        assert_eq!(f(&[0.0], 4), ["0"]);
        assert_eq!(f(&[-0.5, 1e-20], 4), ["-5e-01", " 1e-20"]);
    }

    #[test]
    fn zapsmall_and_round_match_r() {
        // zapsmall(c(450.6667, 2034.2593, 1002.7778, 5745.1111), 4) = 451 2034 1003 5745
        assert_eq!(
            zapsmall(&[450.6667, 2034.2593, 1002.7778, 5745.1111], 4),
            [451.0, 2034.0, 1003.0, 5745.0]
        );
        // zapsmall(c(450.6667, 1017.1296, 501.3889, 119.6898), 4) = 450.7 1017.1 501.4 119.7
        assert_eq!(
            zapsmall(&[450.6667, 1017.1296, 501.3889, 119.6898], 4),
            [450.7, 1017.1, 501.4, 119.7]
        );
        assert_eq!(round(3.76529, 3), 3.765);
        assert_eq!(round(1234.5, -2), 1200.0);
    }

    #[test]
    fn format_pval_matches_r() {
        // format.pval(c(0.05821298, 0.00069262, 0.02104419), digits = 3)
        assert_eq!(
            format_pval(&[0.05821298, 0.00069262, 0.02104419], 3, f64::EPSILON),
            ["0.058213", "0.000693", "0.021044"]
        );
        // format.pval(c(1e-20, 0.5, 0.00001), digits = 3)
        assert_eq!(
            format_pval(&[1e-20, 0.5, 0.00001], 3, f64::EPSILON),
            ["<2e-16", "0.5", "1e-05"]
        );
        // format.pval(1e-20, digits = 3)
        assert_eq!(format_pval(&[1e-20], 3, f64::EPSILON), ["<2e-16"]);
    }

    #[test]
    fn stars_are_closed_on_the_right() {
        // symnum(c(0.001, 0.0011, 0.01, 0.05, 0.1, 0.10001), ...) in R
        let got: Vec<_> = [0.0, 0.001, 0.0011, 0.01, 0.05, 0.1, 0.10001]
            .iter()
            .map(|&p| stars(p))
            .collect();
        assert_eq!(got, ["***", "***", "**", "**", "*", ".", " "]);
    }
}
