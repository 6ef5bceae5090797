//! Standard errors and correlations of fitted parameters, from the Jacobian at the fit.
//!
//! For weighted residuals r (n of them) with Jacobian J (n x p) at the least-squares
//! point, the linearised covariance of the parameters is
//!
//! ```text
//! C = s^2 (J^T J)^-1,   s^2 = sum_i r_i^2 / (n - p)
//! ```
//!
//! (the residual variance scales it, as `scipy.optimize.curve_fit` does by default and as
//! any least-squares text derives for y = f(x, theta) + e with e ~ N(0, sigma^2)). The
//! standard errors are sqrt(C_kk) in each parameter's own unit and the correlations
//! C_kl / (se_k se_l). A parameter held at one of its bounds is not a stationary point of
//! the cost along that axis, so its figure describes the curvature there, not a spread.
//!
//! On synthetic data made by the model itself the residuals are the solver's rounding
//! floor, so the standard errors say how finely that floor lets the fit resolve each
//! parameter; on measured data they are the usual statistical ones.

use nalgebra::DMatrix;
use serde::Serialize;

/// The linearised uncertainty of a least-squares fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Uncertainty {
    /// Standard error of each parameter, in that parameter's unit.
    pub standard_errors: Vec<f64>,
    /// Correlation matrix of the parameters (p x p, rows), dimensionless, 1 on the
    /// diagonal.
    pub correlation: Vec<Vec<f64>>,
    /// Residual variance s^2 = sum r^2 / (n - p), in the squared unit of the residuals.
    pub residual_variance: f64,
    /// Degrees of freedom n - p.
    pub degrees_of_freedom: usize,
}

/// The uncertainty of the fit whose weighted residuals are `residuals` and whose weighted
/// Jacobian is `j` (one row per residual, one column per parameter). `None` when there are
/// no more residuals than parameters or when J^T J is singular (a parameter the data do not
/// see, or two that they see only together).
pub fn from_jacobian(residuals: &[f64], j: &DMatrix<f64>) -> Option<Uncertainty> {
    let (n, p) = j.shape();
    if p == 0 || n <= p || residuals.len() != n {
        return None;
    }
    let jtj = j.transpose() * j;
    let inverse = jtj.cholesky()?.inverse();
    let dof = n - p;
    let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / dof as f64;
    let standard_errors: Vec<f64> = (0..p).map(|k| (s2 * inverse[(k, k)]).sqrt()).collect();
    let correlation = (0..p)
        .map(|k| {
            (0..p)
                .map(|l| {
                    let d = (inverse[(k, k)] * inverse[(l, l)]).sqrt();
                    if k == l { 1.0 } else { inverse[(k, l)] / d }
                })
                .collect()
        })
        .collect();
    Some(Uncertainty {
        standard_errors,
        correlation,
        residual_variance: s2,
        degrees_of_freedom: dof,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line y = a + b x fitted by least squares has the textbook standard errors
    /// se(b) = s / sqrt(Sxx), se(a) = s sqrt(1/n + mean(x)^2 / Sxx) and the correlation
    /// corr(a, b) = -mean(x) / sqrt(mean(x^2)), with s^2 = RSS / (n - 2).
    #[test]
    fn a_straight_line_has_the_textbook_standard_errors() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.1, 1.9, 4.2, 5.8, 8.1, 9.9];
        let n = x.len() as f64;
        let mx = x.iter().sum::<f64>() / n;
        let my = y.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
        let sxy: f64 = x.iter().zip(&y).map(|(u, v)| (u - mx) * (v - my)).sum();
        let b = sxy / sxx;
        let a = my - b * mx;
        let residuals: Vec<f64> = x.iter().zip(&y).map(|(u, v)| a + b * u - v).collect();
        let jacobian = DMatrix::from_fn(x.len(), 2, |i, k| if k == 0 { 1.0 } else { x[i] });
        let u = from_jacobian(&residuals, &jacobian).unwrap();
        let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / (n - 2.0);
        let mx2 = x.iter().map(|v| v * v).sum::<f64>() / n;
        let close = |got: f64, want: f64| (got - want).abs() <= 1e-12 * want.abs().max(1.0);
        assert_eq!(u.degrees_of_freedom, 4);
        assert!(close(u.residual_variance, s2));
        assert!(close(u.standard_errors[1], (s2 / sxx).sqrt()), "{u:?}");
        assert!(
            close(
                u.standard_errors[0],
                (s2 * (1.0 / n + mx * mx / sxx)).sqrt()
            ),
            "{u:?}"
        );
        assert!(close(u.correlation[0][1], -mx / mx2.sqrt()), "{u:?}");
        assert!(close(u.correlation[1][0], u.correlation[0][1]));
        assert_eq!(u.correlation[0][0], 1.0);
    }

    /// No figures without spare residuals or with a parameter the data cannot see.
    #[test]
    fn too_few_residuals_or_a_blind_parameter_give_none() {
        assert!(from_jacobian(&[0.1, 0.2], &DMatrix::identity(2, 2)).is_none());
        let blind = DMatrix::from_fn(4, 2, |i, k| if k == 0 { i as f64 } else { 0.0 });
        assert!(from_jacobian(&[0.1, -0.1, 0.2, 0.0], &blind).is_none());
        assert!(from_jacobian(&[], &DMatrix::zeros(0, 0)).is_none());
    }
}
