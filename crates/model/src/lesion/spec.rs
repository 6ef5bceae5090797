//! The lesion specification: what a lesion is, its one-line form (`rupture:S@F`, ...) and
//! the lesion file (`extensor-lesions/1`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::skeleton::{Body, Posture};

/// Where along a string a rupture cuts when its spec gives no fraction: the middle.
pub const DEFAULT_RUPTURE_FRACTION: f64 = 0.5;

/// One lesion of the extensor mechanism (or of any structure of a model).
///
/// `structure` names every string of a structure (`midline_restraint`: all 24 of them) or
/// one string by its name (`triangular_ligament_p2`).
#[derive(Debug, Clone, PartialEq)]
pub enum Lesion {
    /// The structure is cut at `fraction` of its length (0 its first node, 1 its last; by
    /// drape length at the model's reference posture): the span between named nodes that
    /// holds the cut is removed, and what no longer holds anything is pruned.
    Rupture {
        /// Structure or string name.
        structure: String,
        /// Where along it, in [0, 1].
        fraction: f64,
    },
    /// Every matched string's rest length grows by `mm` (a tendon repaired long).
    Lengthen {
        /// Structure or string name.
        structure: String,
        /// Added rest length (mm, >= 0).
        mm: f64,
    },
    /// Every matched string's Young's modulus (so its stiffness E A / L) is scaled by
    /// `factor` (a scarred or attenuated structure).
    Weaken {
        /// Structure or string name.
        structure: String,
        /// Scale of E (finite, > 0; below 1 weakens).
        factor: f64,
    },
    /// The structure's named nodes that lie over `bone` are fixed to it where they lie at
    /// the posture the lesions are applied in (an adhesion, a scar).
    Adhere {
        /// Structure or string name.
        structure: String,
        /// The bone it sticks to.
        bone: Body,
    },
}

/// A lesion spec that does not parse: the spec and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{spec}: {message}")]
pub struct LesionSpecError {
    /// The spec as given.
    pub spec: String,
    /// What is wrong, and what the form is.
    pub message: String,
}

/// The forms a spec may take, for error messages.
pub const SPEC_FORMS: &str = "rupture:STRUCTURE[@FRACTION], lengthen:STRUCTURE:MM, weaken:STRUCTURE:FACTOR or adhere:STRUCTURE:BONE";

impl Lesion {
    /// Parses a one-line spec: `rupture:STRUCTURE[@FRACTION]` (fraction in [0, 1], default
    /// 0.5), `lengthen:STRUCTURE:MM` (mm >= 0), `weaken:STRUCTURE:FACTOR` (a finite factor
    /// above 0), `adhere:STRUCTURE:BONE` (`metacarpal`, `proximal`, `middle`, `distal`). Whether
    /// the structure exists is checked when the lesion is applied to a model.
    pub fn parse(spec: &str) -> Result<Lesion, LesionSpecError> {
        let bad = |message: String| LesionSpecError {
            spec: spec.to_string(),
            message,
        };
        let text = spec.trim();
        let Some((kind, rest)) = text.split_once(':') else {
            return Err(bad(format!("expected {SPEC_FORMS}")));
        };
        let structure_of = |s: &str| -> Result<String, LesionSpecError> {
            let s = s.trim();
            if s.is_empty() {
                Err(bad(format!("no structure named (expected {SPEC_FORMS})")))
            } else if s.contains([':', '@', ' ']) {
                Err(bad(format!(
                    "{s:?} is not a structure or string name (expected {SPEC_FORMS})"
                )))
            } else {
                Ok(s.to_string())
            }
        };
        let number = |what: &str, v: &str| -> Result<f64, LesionSpecError> {
            v.trim()
                .parse::<f64>()
                .map_err(|e| bad(format!("{what} {v:?} is not a number ({e})")))
        };
        match kind.trim() {
            "rupture" => {
                let (s, fraction) = match rest.split_once('@') {
                    Some((s, f)) => (s, number("the fraction", f)?),
                    None => (rest, DEFAULT_RUPTURE_FRACTION),
                };
                if !(fraction.is_finite() && (0.0..=1.0).contains(&fraction)) {
                    return Err(bad(format!(
                        "the fraction {fraction} is outside [0, 1] (0 is the structure's \
                         first node, 1 its last)"
                    )));
                }
                Ok(Lesion::Rupture {
                    structure: structure_of(s)?,
                    fraction,
                })
            }
            "lengthen" | "weaken" | "adhere" => {
                let Some((s, value)) = rest.split_once(':') else {
                    return Err(bad(format!(
                        "{kind} needs a value after the structure (expected {SPEC_FORMS})"
                    )));
                };
                let structure = structure_of(s)?;
                match kind.trim() {
                    "lengthen" => {
                        let mm = number("the length", value)?;
                        if !(mm.is_finite() && mm >= 0.0) {
                            return Err(bad(format!(
                                "the length {mm} mm must be finite and >= 0 (a rest length \
                                 added to the structure)"
                            )));
                        }
                        Ok(Lesion::Lengthen { structure, mm })
                    }
                    "weaken" => {
                        let factor = number("the factor", value)?;
                        if !(factor.is_finite() && factor > 0.0) {
                            return Err(bad(format!(
                                "the factor {factor} must be finite and > 0 (the scale of \
                                 Young's modulus; a rupture is rupture:{structure})"
                            )));
                        }
                        Ok(Lesion::Weaken { structure, factor })
                    }
                    _ => {
                        let bone = Body::from_name(value.trim())
                            .filter(|b| *b != Body::Ground)
                            .ok_or_else(|| {
                                bad(format!(
                                    "unknown bone {:?} (one of metacarpal, proximal, middle, \
                                     distal)",
                                    value.trim()
                                ))
                            })?;
                        Ok(Lesion::Adhere { structure, bone })
                    }
                }
            }
            other => Err(bad(format!(
                "unknown kind {other:?} (expected {SPEC_FORMS})"
            ))),
        }
    }

    /// The structure or string name the lesion applies to.
    pub fn structure(&self) -> &str {
        match self {
            Lesion::Rupture { structure, .. }
            | Lesion::Lengthen { structure, .. }
            | Lesion::Weaken { structure, .. }
            | Lesion::Adhere { structure, .. } => structure,
        }
    }

    /// Its kind: `rupture`, `lengthen`, `weaken` or `adhere`.
    pub fn kind(&self) -> &'static str {
        match self {
            Lesion::Rupture { .. } => "rupture",
            Lesion::Lengthen { .. } => "lengthen",
            Lesion::Weaken { .. } => "weaken",
            Lesion::Adhere { .. } => "adhere",
        }
    }
}

/// The spec again, in the form [`Lesion::parse`] reads (a rupture always with its fraction;
/// numbers in the shortest form that reads back to the same value).
impl fmt::Display for Lesion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Lesion::Rupture {
                structure,
                fraction,
            } => write!(f, "rupture:{structure}@{fraction}"),
            Lesion::Lengthen { structure, mm } => write!(f, "lengthen:{structure}:{mm}"),
            Lesion::Weaken { structure, factor } => write!(f, "weaken:{structure}:{factor}"),
            Lesion::Adhere { structure, bone } => write!(f, "adhere:{structure}:{bone}"),
        }
    }
}

impl FromStr for Lesion {
    type Err = LesionSpecError;
    fn from_str(s: &str) -> Result<Lesion, LesionSpecError> {
        Lesion::parse(s)
    }
}

/// A lesion is written in files as its spec string.
impl Serialize for Lesion {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Lesion {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Lesion, D::Error> {
        let text = String::deserialize(d)?;
        Lesion::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// A lesion file (`extensor-lesions/1`): a named set of lesions with its clinical source,
/// e.g. experiments/lesions/mallet.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LesionFile {
    /// `extensor-lesions/1`.
    pub schema: String,
    /// Short name, e.g. `mallet`.
    pub name: String,
    /// What the lesion is, clinically.
    pub description: String,
    /// The clinical source the lesion follows (a citation).
    pub source: String,
    /// The posture an adhesion is pinned in (degrees), where the file has one: the posture
    /// the finger healed in. A command uses its own posture when this is absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pinned_at: Option<Posture>,
    /// The lesions, applied in order.
    pub lesions: Vec<Lesion>,
}

impl LesionFile {
    /// Schema name of lesion files.
    pub const SCHEMA: &'static str = "extensor-lesions/1";

    /// Parses a lesion file's text; `source` names it in errors, which name the key (a
    /// bad spec: `lesions[1]`).
    pub fn parse(text: &str, source: &str) -> Result<LesionFile, crate::ModelError> {
        let file: LesionFile = crate::json::parse_json_typed(text, source)?;
        let bad = |loc: &str, msg: String| Err(crate::ModelError::invalid(source, loc, msg));
        if file.schema != Self::SCHEMA {
            return bad(
                "schema",
                format!("is {:?}; expected {:?}", file.schema, Self::SCHEMA),
            );
        }
        if file.lesions.is_empty() {
            return bad(
                "lesions",
                "is empty: a lesion file names at least one".into(),
            );
        }
        if let Some(p) = &file.pinned_at
            && let Err(m) = p.check()
        {
            return bad("pinned_at", m);
        }
        Ok(file)
    }

    /// Reads a lesion file; errors name the file and the key.
    pub fn read(path: &std::path::Path) -> Result<LesionFile, crate::ModelError> {
        let text = crate::files::read_text(path)?;
        LesionFile::parse(&text, &path.display().to_string())
    }
}
