//! Passive joint moments: what the joints' own tissues (capsule, ligaments, skin and the
//! relaxed muscles) exert on the finger at an angle, the moment the free finger balances
//! against the network's torques ([`crate::free_posture`]).
//!
//! A passive file (`extensor-passive/1`, data/passive/*.json; data/passive/README.md gives
//! the shipped ones and their sources) gives one curve per flexion joint:
//!
//! - `cubic`: τ = c3 θ³ + c2 θ² + c1 θ + c0, τ in N·m and θ in rad (Kamper, Hornby and
//!   Rymer 2002's form);
//! - `double_exponential`: M = A1 [e^(−k1 (θ − θ1)) − 1] − A2 [e^(k2 (θ − θ2)) − 1], M in
//!   N·cm and θ in degrees (Knutson et al. 2000's form for the MCP);
//! - `none`: no passive moment at that joint.
//!
//! The sign convention is the project's: θ is flexion (positive flexes), and τ is the moment
//! the tissues exert *on the distal bones* about the joint's axis of positive flexion, so a
//! restoring moment falls as the joint flexes (dτ/dθ < 0) and is zero at the joint's relaxed
//! angle.
//!
//! Every curve comes with the range its source fitted it over (`fit_range_deg`) and the
//! range this model uses it over (`range_deg`, inside the fit's). Outside `range_deg` the
//! moment continues linearly with the curve's value and slope at the range's end, so it
//! stays restoring however far the joint goes, and [`PassiveJoint::outside`] says so (a
//! result records it as a warning). A file is refused if a curve is not restoring
//! (dτ/dθ > 0) somewhere in its `range_deg`: such a curve would push the joint away from its
//! rest and give the free finger equilibria no tissue makes.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::ModelError;
use crate::skeleton::Joint;

/// One joint's passive moment-angle curve, as a file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Curve {
    /// τ = c3 θ³ + c2 θ² + c1 θ + c0: τ in N·m, θ in rad.
    Cubic {
        /// N·m/rad³.
        c3: f64,
        /// N·m/rad².
        c2: f64,
        /// N·m/rad.
        c1: f64,
        /// N·m.
        c0: f64,
    },
    /// M = A1 [e^(−k1 (θ − θ1)) − 1] − A2 [e^(k2 (θ − θ2)) − 1]: M in N·cm, θ in degrees.
    DoubleExponential {
        /// A1 (N·cm), > 0.
        a1: f64,
        /// k1 (1/deg), > 0.
        k1: f64,
        /// θ1 (deg).
        theta1: f64,
        /// A2 (N·cm), > 0.
        a2: f64,
        /// k2 (1/deg), > 0.
        k2: f64,
        /// θ2 (deg).
        theta2: f64,
    },
    /// No passive moment.
    None,
}

impl Curve {
    /// The moment (N·mm) and its derivative (N·mm/rad) at `theta` (rad), from the formula
    /// alone (no range).
    pub fn eval(&self, theta: f64) -> (f64, f64) {
        match *self {
            Curve::Cubic { c3, c2, c1, c0 } => {
                let t = theta;
                let tau = ((c3 * t + c2) * t + c1) * t + c0;
                let slope = (3.0 * c3 * t + 2.0 * c2) * t + c1;
                (tau * 1e3, slope * 1e3)
            }
            Curve::DoubleExponential {
                a1,
                k1,
                theta1,
                a2,
                k2,
                theta2,
            } => {
                let d = theta.to_degrees();
                let e1 = (-k1 * (d - theta1)).exp();
                let e2 = (k2 * (d - theta2)).exp();
                let m = a1 * (e1 - 1.0) - a2 * (e2 - 1.0);
                let dm_ddeg = -k1 * a1 * e1 - k2 * a2 * e2;
                // N·cm -> N·mm; per degree -> per radian.
                (m * 10.0, dm_ddeg * 10.0 * 180.0 / std::f64::consts::PI)
            }
            Curve::None => (0.0, 0.0),
        }
    }

    /// An antiderivative of the moment, ∫ τ dθ (N·mm·rad), at `theta` (rad).
    pub fn integral(&self, theta: f64) -> f64 {
        match *self {
            Curve::Cubic { c3, c2, c1, c0 } => {
                let t = theta;
                1e3 * t * (c0 + t * (c1 / 2.0 + t * (c2 / 3.0 + t * c3 / 4.0)))
            }
            Curve::DoubleExponential {
                a1,
                k1,
                theta1,
                a2,
                k2,
                theta2,
            } => {
                // ∫ M dd = A1 (−e1/k1 − d) − A2 (e2/k2 − d), d in degrees, M in N·cm;
                // τ dθ = 10 M (π/180) dd in N·mm·rad.
                let d = theta.to_degrees();
                let e1 = (-k1 * (d - theta1)).exp();
                let e2 = (k2 * (d - theta2)).exp();
                let m = a1 * (-e1 / k1 - d) - a2 * (e2 / k2 - d);
                m * 10.0 * std::f64::consts::PI / 180.0
            }
            Curve::None => 0.0,
        }
    }

    /// The largest slope dτ/dθ (N·mm/rad) over [lo, hi] (rad) and where it is (rad): for a
    /// cubic at an end or at its slope's stationary point; the double exponential's slope,
    /// −k1 A1 e^(−k1 (θ − θ1)) − k2 A2 e^(k2 (θ − θ2)), is negative everywhere when A1, k1,
    /// A2, k2 > 0 (which reading checks), so the ends serve.
    fn max_slope(&self, lo: f64, hi: f64) -> (f64, f64) {
        let mut candidates = vec![lo, hi];
        if let Curve::Cubic { c3, c2, .. } = *self
            && c3 != 0.0
        {
            let t = -c2 / (3.0 * c3);
            if t > lo && t < hi {
                candidates.push(t);
            }
        }
        candidates
            .into_iter()
            .map(|t| (self.eval(t).1, t))
            .fold(
                (f64::NEG_INFINITY, lo),
                |a, b| if b.0 > a.0 { b } else { a },
            )
    }
}

/// One joint's curve in a passive file, with its ranges and source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassiveJointSpec {
    /// The curve.
    pub curve: Curve,
    /// The range of angles the source fitted the curve over (deg), for the record.
    pub fit_range_deg: [f64; 2],
    /// The range this model uses the curve over (deg), inside `fit_range_deg`; outside it the
    /// moment continues linearly (see the module docs).
    pub range_deg: [f64; 2],
    /// Where the numbers come from (paper, table, and how they were read).
    pub source: String,
    /// Why this range, what is doubtful about the numbers.
    #[serde(default)]
    pub note: String,
}

/// A passive file (`extensor-passive/1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassiveFile {
    /// `extensor-passive/1`.
    pub schema: String,
    /// A short name, recorded in results.
    pub name: String,
    /// What the file models.
    #[serde(default)]
    pub description: String,
    /// Doubts about the numbers that every result made with this file repeats.
    #[serde(default)]
    pub caveats: Vec<String>,
    /// One curve per flexion joint, by joint name (`mcp_flexion`, `pip_flexion`,
    /// `dip_flexion`): all three must be given (a joint without passive moment says
    /// `{"kind": "none"}`).
    pub joints: BTreeMap<String, PassiveJointSpec>,
}

impl PassiveFile {
    /// Schema name of passive files.
    pub const SCHEMA: &'static str = "extensor-passive/1";
}

/// One joint's passive moment, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveJoint {
    /// The curve.
    pub curve: Curve,
    /// The range the curve is used over (rad).
    pub range: (f64, f64),
    /// The same in degrees, as the file gives it.
    pub range_deg: (f64, f64),
    /// The range its source fitted it over (deg).
    pub fit_range_deg: (f64, f64),
}

/// Where an angle lies with respect to a passive curve's ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outside {
    /// Beyond the range the model uses the curve over, but within the fit's: the moment is
    /// the linear continuation.
    UsedRange,
    /// Beyond the range its source fitted it over: the moment is the linear continuation,
    /// an extrapolation of the measurements.
    FitRange,
}

impl PassiveJoint {
    /// The moment (N·mm, positive flexes) the joint's tissues exert at `theta` (rad), and its
    /// derivative (N·mm/rad): the curve inside the used range, its tangent at the nearer
    /// end outside it.
    pub fn moment(&self, theta: f64) -> (f64, f64) {
        let (lo, hi) = self.range;
        let end = theta.clamp(lo, hi);
        let (tau, slope) = self.curve.eval(end);
        (tau + slope * (theta - end), slope)
    }

    /// The tissues' elastic energy (N·mm) at `theta` (rad), −∫ τ dθ from 0 (or from the
    /// used range's nearer end where 0 lies outside it): the potential whose derivative is
    /// −[`Self::moment`], the curve's inside the range, its tangent's outside.
    pub fn energy(&self, theta: f64) -> f64 {
        let (lo, hi) = self.range;
        let from = 0f64.clamp(lo, hi);
        let end = theta.clamp(lo, hi);
        let inside = self.curve.integral(end) - self.curve.integral(from);
        let (tau, slope) = self.curve.eval(end);
        let d = theta - end;
        -(inside + tau * d + 0.5 * slope * d * d)
    }

    /// The stiffness −dτ/dθ (N·mm/rad) at `theta` (rad).
    pub fn stiffness(&self, theta: f64) -> f64 {
        -self.moment(theta).1
    }

    /// Whether `theta` (rad) lies outside the used range or outside the fit's range.
    pub fn outside(&self, theta: f64) -> Option<Outside> {
        let deg = theta.to_degrees();
        if deg < self.fit_range_deg.0 || deg > self.fit_range_deg.1 {
            Some(Outside::FitRange)
        } else if deg < self.range_deg.0 || deg > self.range_deg.1 {
            Some(Outside::UsedRange)
        } else {
            None
        }
    }

    /// The relaxed angle (rad): where the moment is zero, found by bisection between −π/2
    /// and π/2 (the moment is non-increasing, so there is at most one interval of zeros);
    /// `None` for a joint with no passive moment, or one whose moment does not change sign.
    pub fn relaxed_angle(&self) -> Option<f64> {
        if self.curve == Curve::None {
            return None;
        }
        let (mut a, mut b) = (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        let f = |t: f64| self.moment(t).0;
        if f(a) < 0.0 || f(b) > 0.0 {
            return None;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if f(m) > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        Some(0.5 * (a + b))
    }
}

/// The passive moments of the three flexion joints.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveModel {
    /// The file's name.
    pub name: String,
    /// Where it was read from (for messages and results).
    pub source: String,
    /// Its caveats.
    pub caveats: Vec<String>,
    /// MCP, PIP and DIP, in the order of [`Joint::FLEXION`].
    pub joints: [PassiveJoint; 3],
}

impl PassiveModel {
    /// Reads and checks a passive file; errors name the file and the key.
    pub fn read(path: &Path) -> Result<PassiveModel, ModelError> {
        let text = crate::files::read_text(path)?;
        PassiveModel::parse(&text, &path.display().to_string())
    }

    /// Parses and checks a passive file's text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<PassiveModel, ModelError> {
        let file: PassiveFile = crate::json::parse_json_typed(text, source)?;
        PassiveModel::from_file(&file, source)
    }

    /// Checks a passive file: its schema, exactly the three flexion joints, finite numbers,
    /// ordered ranges with the used range inside the fit's, the double exponential's
    /// constants positive, and every curve restoring (dτ/dθ ≤ 0) over its used range.
    pub fn from_file(file: &PassiveFile, source: &str) -> Result<PassiveModel, ModelError> {
        let bad = |loc: String, msg: String| ModelError::invalid(source, loc, msg);
        if file.schema != PassiveFile::SCHEMA {
            return Err(bad(
                "schema".into(),
                format!(
                    "expected {:?}, found {:?}",
                    PassiveFile::SCHEMA,
                    file.schema
                ),
            ));
        }
        for name in file.joints.keys() {
            if !Joint::FLEXION.iter().any(|j| j.name() == name) {
                return Err(bad(
                    format!("joints.{name}"),
                    "not a flexion joint (mcp_flexion, pip_flexion, dip_flexion)".into(),
                ));
            }
        }
        let mut joints = Vec::new();
        for joint in Joint::FLEXION {
            let key = format!("joints.{}", joint.name());
            let spec = file.joints.get(joint.name()).ok_or_else(|| {
                bad(
                    key.clone(),
                    "missing: give a curve for every flexion joint ({\"kind\": \"none\"} for none)"
                        .into(),
                )
            })?;
            let [flo, fhi] = spec.fit_range_deg;
            let [lo, hi] = spec.range_deg;
            if !([flo, fhi, lo, hi].iter().all(|v| v.is_finite()) && flo < fhi && lo < hi) {
                return Err(bad(
                    key,
                    format!(
                        "ranges must be finite and ordered (fit_range_deg {:?}, range_deg {:?})",
                        spec.fit_range_deg, spec.range_deg
                    ),
                ));
            }
            if lo < flo || hi > fhi {
                return Err(bad(
                    format!("{key}.range_deg"),
                    format!(
                        "{:?} reaches beyond the range the curve was fitted over, {:?}: the \
                         model continues a curve linearly outside range_deg, it does not \
                         extrapolate the formula",
                        spec.range_deg, spec.fit_range_deg
                    ),
                ));
            }
            let finite = match spec.curve {
                Curve::Cubic { c3, c2, c1, c0 } => [c3, c2, c1, c0].iter().all(|v| v.is_finite()),
                Curve::DoubleExponential {
                    a1,
                    k1,
                    theta1,
                    a2,
                    k2,
                    theta2,
                } => {
                    if !([a1, k1, a2, k2].iter().all(|v| *v > 0.0 && v.is_finite())) {
                        return Err(bad(
                            format!("{key}.curve"),
                            "a1, k1, a2 and k2 must be finite and > 0".into(),
                        ));
                    }
                    theta1.is_finite() && theta2.is_finite()
                }
                Curve::None => true,
            };
            if !finite {
                return Err(bad(
                    format!("{key}.curve"),
                    "coefficients must be finite".into(),
                ));
            }
            let (slope, at) = spec.curve.max_slope(lo.to_radians(), hi.to_radians());
            if slope > 0.0 {
                return Err(bad(
                    format!("{key}.range_deg"),
                    format!(
                        "the curve is not restoring at {:.1} deg (dτ/dθ = {slope:.3} N·mm/rad > 0): \
                         a passive moment must not push the joint away from its rest; narrow \
                         range_deg to where the curve falls",
                        at.to_degrees()
                    ),
                ));
            }
            joints.push(PassiveJoint {
                curve: spec.curve,
                range: (lo.to_radians(), hi.to_radians()),
                range_deg: (lo, hi),
                fit_range_deg: (flo, fhi),
            });
        }
        let joints: [PassiveJoint; 3] = joints.try_into().expect("three flexion joints");
        Ok(PassiveModel {
            name: file.name.clone(),
            source: source.to_string(),
            caveats: file.caveats.clone(),
            joints,
        })
    }

    /// The passive moments (N·mm, positive flexes) at MCP, PIP, DIP flexion `angles` (rad).
    pub fn moments(&self, angles: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| self.joints[k].moment(angles[k]).0)
    }

    /// The tissues' elastic energy (N·mm) at `angles` (rad), summed over the joints.
    pub fn energy(&self, angles: [f64; 3]) -> f64 {
        (0..3).map(|k| self.joints[k].energy(angles[k])).sum()
    }

    /// The passive stiffnesses −dτ/dθ (N·mm/rad) at `angles` (rad).
    pub fn stiffnesses(&self, angles: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| self.joints[k].stiffness(angles[k]))
    }
}
