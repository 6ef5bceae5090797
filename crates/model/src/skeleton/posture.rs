use serde::{Deserialize, Serialize};

/// Joint angles of the finger, in degrees (flexion positive).
///
/// `abd` is MCP ab/adduction, positive toward the radial side (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Posture {
    /// MCP flexion (deg).
    pub mcp: f64,
    /// PIP flexion (deg).
    pub pip: f64,
    /// DIP flexion (deg).
    pub dip: f64,
    /// MCP ab/adduction (deg), positive radial.
    #[serde(default)]
    pub abd: f64,
}

impl Posture {
    /// A posture from MCP, PIP and DIP flexion in degrees, no ab/adduction.
    pub fn new(mcp: f64, pip: f64, dip: f64) -> Posture {
        Posture {
            mcp,
            pip,
            dip,
            abd: 0.0,
        }
    }

    /// The range of each angle a finger can take (deg): MCP flexion -45 to 110 (hyperextension
    /// to full flexion), PIP -20 to 120, DIP -30 to 100, MCP ab/adduction -30 to 30; a
    /// posture outside them is an input error, not a solve.
    pub const RANGES: [(&'static str, f64, f64); 4] = [
        ("mcp", -45.0, 110.0),
        ("pip", -20.0, 120.0),
        ("dip", -30.0, 100.0),
        ("abd", -30.0, 30.0),
    ];

    /// Checks every angle against [`Posture::RANGES`]; the error names the angle.
    pub fn check(&self) -> Result<(), String> {
        for ((name, lo, hi), v) in Self::RANGES
            .iter()
            .zip([self.mcp, self.pip, self.dip, self.abd])
        {
            if !(v.is_finite() && v >= *lo && v <= *hi) {
                return Err(format!(
                    "{name} = {v} deg is outside the range a finger can take ({lo} to {hi} deg)"
                ));
            }
        }
        Ok(())
    }

    /// Parses `MCP,PIP,DIP[,ABD]` in degrees.
    pub fn parse_angles(text: &str) -> Result<Posture, String> {
        let values: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse()).collect();
        let v = values.map_err(|e| format!("posture {text:?}: {e}"))?;
        if !(v.len() == 3 || v.len() == 4) || v.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "posture {text:?}: expected three or four finite angles MCP,PIP,DIP[,ABD] in degrees"
            ));
        }
        let p = Posture {
            mcp: v[0],
            pip: v[1],
            dip: v[2],
            abd: v.get(3).copied().unwrap_or(0.0),
        };
        p.check().map_err(|m| format!("posture {text:?}: {m}"))?;
        Ok(p)
    }
}

/// A file of named postures (`data/postures.json`, schema `extensor-postures/1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureFile {
    /// `extensor-postures/1`.
    pub schema: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// Postures by name.
    pub postures: std::collections::BTreeMap<String, Posture>,
}

impl PostureFile {
    /// Reads a posture file.
    pub fn read(path: &std::path::Path) -> Result<PostureFile, crate::ModelError> {
        let f: PostureFile = crate::json::read_json(path)?;
        Ok(f)
    }

    /// Parses a posture file's text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<PostureFile, crate::ModelError> {
        crate::json::parse_json_typed(text, source)
    }

    /// A posture by name, or parsed from `MCP,PIP,DIP[,ABD]`.
    pub fn resolve(&self, text: &str) -> Result<Posture, String> {
        if let Some(p) = self.postures.get(text) {
            return Ok(*p);
        }
        if text.contains(',') {
            return Posture::parse_angles(text);
        }
        let names: Vec<&str> = self.postures.keys().map(|s| s.as_str()).collect();
        Err(format!(
            "unknown posture {text:?}: use one of {} or MCP,PIP,DIP[,ABD] in degrees",
            names.join(", ")
        ))
    }
}
