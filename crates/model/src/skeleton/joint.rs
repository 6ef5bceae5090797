//! The finger's joints by name: the one place their names are written.

use serde::{Deserialize, Serialize};

use super::Posture;

/// A degree of freedom of the finger: what a joint torque is about and what a posture sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Joint {
    /// MCP flexion (positive flexes).
    McpFlexion,
    /// MCP ab/adduction (positive deviates radially).
    McpAbduction,
    /// PIP flexion.
    PipFlexion,
    /// DIP flexion.
    DipFlexion,
}

impl Joint {
    /// Every joint, in the order scenes list them.
    pub const ALL: [Joint; 4] = [
        Joint::McpFlexion,
        Joint::McpAbduction,
        Joint::PipFlexion,
        Joint::DipFlexion,
    ];

    /// The three flexion joints, proximal to distal.
    pub const FLEXION: [Joint; 3] = [Joint::McpFlexion, Joint::PipFlexion, Joint::DipFlexion];

    /// The name scenes, tables and files use (`mcp_flexion`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Joint::McpFlexion => "mcp_flexion",
            Joint::McpAbduction => "mcp_abduction",
            Joint::PipFlexion => "pip_flexion",
            Joint::DipFlexion => "dip_flexion",
        }
    }

    /// The joint of a name, if it is one.
    pub fn from_name(name: &str) -> Option<Joint> {
        Joint::ALL.into_iter().find(|j| j.name() == name)
    }

    /// This joint's angle in `posture` (deg).
    pub fn angle(self, posture: &Posture) -> f64 {
        match self {
            Joint::McpFlexion => posture.mcp,
            Joint::McpAbduction => posture.abd,
            Joint::PipFlexion => posture.pip,
            Joint::DipFlexion => posture.dip,
        }
    }

    /// `posture` with this joint's angle set to `deg`.
    pub fn with_angle(self, posture: Posture, deg: f64) -> Posture {
        let mut p = posture;
        *match self {
            Joint::McpFlexion => &mut p.mcp,
            Joint::McpAbduction => &mut p.abd,
            Joint::PipFlexion => &mut p.pip,
            Joint::DipFlexion => &mut p.dip,
        } = deg;
        p
    }
}

impl std::fmt::Display for Joint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Joint {
    type Err = String;

    /// Parses a joint's name; the error lists the names.
    fn from_str(s: &str) -> Result<Joint, String> {
        Joint::from_name(s).ok_or_else(|| {
            let names: Vec<&str> = Joint::ALL.iter().map(|j| j.name()).collect();
            format!("{s:?} is not a joint; use one of {}", names.join(", "))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_set_their_own_angle() {
        let p = Posture {
            mcp: 1.0,
            pip: 2.0,
            dip: 3.0,
            abd: 4.0,
        };
        for j in Joint::ALL {
            assert_eq!(j.name().parse::<Joint>(), Ok(j));
            assert_eq!(serde_json::to_string(&j).unwrap(), format!("\"{j}\""));
            let q = j.with_angle(p, 10.0);
            assert_eq!(j.angle(&q), 10.0);
            for other in Joint::ALL.into_iter().filter(|&o| o != j) {
                assert_eq!(other.angle(&q), other.angle(&p), "{j} moved {other}");
            }
        }
        assert!(
            "wrist"
                .parse::<Joint>()
                .unwrap_err()
                .contains("mcp_flexion")
        );
    }
}
