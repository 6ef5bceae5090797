//! The lesion report's result file (`extensor-lesion-report/1`) and its report.md.

use std::fmt::Write;

use extensor_model::lesion::{Effect, LesionRecord};
use serde::{Deserialize, Serialize};

use super::compare::{ArmRow, Comparison, PatternRow, Readings};
use crate::feasible::Record;
use crate::files::{InputFile, Provenance, ResultFile};

/// The feasible sets of one posture, intact and lesioned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeasibleRow {
    /// Posture name.
    pub posture: String,
    /// The intact model's hulls, areas and full-loading point.
    pub intact: Record,
    /// The lesioned model's.
    pub lesioned: Record,
}

/// The free posture of one joint under one load case, intact and lesioned: the deformity
/// ([`super::free::free_postures`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreePostureRow {
    /// The muscles pulling, at the study's load (`EDC`, `EDC+UI+RI+LU`).
    pub muscles: String,
    /// Joint.
    pub joint: String,
    /// The intact finger's free angle (deg, flexion positive).
    pub intact_deg: f64,
    /// The lesioned finger's free angle (deg).
    pub lesioned_deg: f64,
    /// Lesioned minus intact (deg): an extension lag where positive.
    pub deformity_deg: f64,
}

/// The lesion report (`lesion.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LesionReport {
    /// `extensor-lesion-report/1`.
    pub schema: String,
    /// The lesion set's name (its file's, or `lesions` for specs on the command line).
    pub name: String,
    /// What it is, clinically.
    pub description: String,
    /// The clinical source.
    pub source: String,
    /// The model's name.
    pub model: String,
    /// What the lesions did.
    pub lesions: LesionRecord,
    /// The study's muscles.
    pub muscles: Vec<String>,
    /// The load of each (N).
    pub load_n: f64,
    /// The postures (name, MCP, PIP, DIP in degrees).
    pub postures: Vec<(String, [f64; 3])>,
    /// Tendon forces and joint torques: each muscle alone and all, per posture.
    pub patterns: Vec<PatternRow>,
    /// Moment arms.
    pub moment_arms: Vec<ArmRow>,
    /// The feasible sets.
    pub feasible: Vec<FeasibleRow>,
    /// The free posture under the study's load, per load case and joint (empty when
    /// [`Comparison::report`]'s caller did not solve it).
    pub free_posture: Vec<FreePostureRow>,
    /// How `free_posture` was solved (passive model, start, tolerance), or `not solved`.
    pub free_posture_note: String,
    /// Solves that failed.
    pub failures: Vec<String>,
    /// Equilibria solved.
    pub solves: usize,
    /// The solver's residual tolerance (N).
    pub solver_tolerance_n: f64,
    /// The worst residual of any solve (N).
    pub worst_residual_n: f64,
    /// Input files.
    pub inputs: Vec<InputFile>,
    /// How it was made.
    pub provenance: Provenance,
}

impl ResultFile for LesionReport {
    const SCHEMA: &'static str = "extensor-lesion-report/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// The figures report.md shows, as paths relative to it.
#[derive(Debug, Clone, Default)]
pub struct Figures {
    /// The two pictures per posture: (posture, intact, lesioned).
    pub pictures: Vec<(String, String, String)>,
    /// The tendon forces (feasible tendon force sets).
    pub tendon: Option<String>,
    /// The fingertip force sets.
    pub fingertip: Option<String>,
    /// The joint torques.
    pub torques: Option<String>,
    /// The moment arms.
    pub moment_arms: Option<String>,
}

impl Comparison {
    /// The result file of this comparison.
    #[allow(clippy::too_many_arguments)]
    pub fn report(
        &self,
        name: &str,
        description: &str,
        source: &str,
        model: &str,
        lesions: &LesionRecord,
        inputs: &super::LesionInputs,
        files: Vec<InputFile>,
        provenance: Provenance,
    ) -> LesionReport {
        let worst = self
            .intact
            .iter()
            .chain(&self.lesioned)
            .map(|g| g.record.worst_residual_n)
            .fold(0.0, f64::max);
        LesionReport {
            schema: LesionReport::SCHEMA.into(),
            name: name.into(),
            description: description.into(),
            source: source.into(),
            model: model.into(),
            lesions: lesions.clone(),
            muscles: inputs.muscles.to_vec(),
            load_n: inputs.load_n,
            postures: inputs
                .postures
                .iter()
                .map(|(n, p)| (n.clone(), [p.mcp, p.pip, p.dip]))
                .collect(),
            patterns: self.patterns.clone(),
            moment_arms: self.moment_arms.clone(),
            feasible: self
                .intact
                .iter()
                .zip(&self.lesioned)
                .map(|(i, l)| FeasibleRow {
                    posture: i.record.posture.clone(),
                    intact: i.record.clone(),
                    lesioned: l.record.clone(),
                })
                .collect(),
            free_posture: Vec::new(),
            free_posture_note: "not solved".into(),
            failures: self.failures.clone(),
            solves: self.solves,
            solver_tolerance_n: inputs.options.tolerance,
            worst_residual_n: worst,
            inputs: files,
            provenance,
        }
    }
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| unsigned_zero(format!("{x:.digits$}")))
}

/// `-0.00` (a tiny negative number, or -0) written as `0.00`.
fn unsigned_zero(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

fn change(a: Option<f64>, b: Option<f64>, digits: usize) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:+.digits$}", b - a),
        _ => "-".into(),
    }
}

impl LesionReport {
    /// report.md: one section per comparison, each with its table and its figure.
    pub fn markdown(&self, figures: &Figures) -> String {
        let mut s = String::new();
        let specs: Vec<String> = self
            .lesions
            .lesions
            .iter()
            .map(ToString::to_string)
            .collect();
        let _ = writeln!(s, "# Lesion report: {} ({} model)\n", self.name, self.model);
        if !self.description.is_empty() {
            let _ = writeln!(s, "{}\n", self.description);
        }
        if !self.source.is_empty() {
            let _ = writeln!(s, "Clinical source: {}\n", self.source);
        }
        let _ = writeln!(
            s,
            "Lesions: `{}`. Loads: {} at {} N, each alone and all together. Postures: {}. \
             {} equilibria, worst residual {:.1e} N (tolerance {:.0e} N); git revision {}.\n",
            specs.join("`, `"),
            self.muscles.join(", "),
            self.load_n,
            self.postures
                .iter()
                .map(|(n, p)| format!("{n} ({}, {}, {})", p[0], p[1], p[2]))
                .collect::<Vec<_>>()
                .join(", "),
            self.solves,
            self.worst_residual_n,
            self.solver_tolerance_n,
            self.provenance.git_revision
        );
        self.what_was_done(&mut s);
        if !self.failures.is_empty() {
            let _ = writeln!(s, "**Solves that failed** (left out of the tables):\n");
            for f in &self.failures {
                let _ = writeln!(s, "- {f}");
            }
            s.push('\n');
        }
        self.free_posture_section(&mut s);
        self.forces_section(&mut s, figures);
        self.torques_section(&mut s, figures);
        self.arms_section(&mut s, figures);
        self.feasible_section(&mut s, figures);
        self.pictures_section(&mut s, figures);
        s
    }

    fn what_was_done(&self, s: &mut String) {
        let _ = writeln!(s, "## What the lesions did to the network\n");
        for e in &self.lesions.effects {
            let line = match e {
                Effect::Cut {
                    lesion,
                    string,
                    between,
                    parts,
                } => format!(
                    "`{lesion}`: `{string}` cut between `{}` and `{}`; left: {}",
                    between[0],
                    between[1],
                    if parts.is_empty() {
                        "nothing".to_string()
                    } else {
                        parts
                            .iter()
                            .map(|(n, l)| format!("`{n}` ({l:.2} mm)"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ),
                Effect::Trimmed {
                    string,
                    node,
                    rest_length_mm,
                } => format!(
                    "`{string}`: its dangling end `{node}` removed (rest length now {rest_length_mm:.2} mm)"
                ),
                Effect::Removed { string, reason } => format!("`{string}` removed: {reason}"),
                Effect::RestLength {
                    lesion,
                    string,
                    from_mm,
                    to_mm,
                } => format!("`{lesion}`: `{string}` rest length {from_mm:.3} -> {to_mm:.3} mm"),
                Effect::YoungsModulus {
                    lesion,
                    string,
                    from_mpa,
                    to_mpa,
                } => format!("`{lesion}`: `{string}` E {from_mpa:.1} -> {to_mpa:.1} MPa"),
                Effect::Pinned {
                    lesion,
                    node,
                    bone,
                    distance_mm,
                    ..
                } => format!(
                    "`{lesion}`: node `{node}` pinned to the {bone} ({distance_mm:.2} mm from its shaft)"
                ),
                Effect::LeftFree { lesion, node, over } => {
                    format!("`{lesion}`: node `{node}` left free (it lies over the {over})")
                }
                Effect::Detached { muscle } => format!(
                    "muscle {muscle} detached: its tendon no longer reaches a bone, so its force is left out"
                ),
            };
            let _ = writeln!(s, "- {line}");
        }
        if let Some(p) = &self.lesions.pinned_at {
            let _ = writeln!(
                s,
                "\nAdhesions pinned where the unloaded drape lies at MCP {}, PIP {}, DIP {} deg.",
                p.mcp, p.pip, p.dip
            );
        }
        s.push('\n');
    }

    fn free_posture_section(&self, s: &mut String) {
        let _ = writeln!(s, "## Free posture (the deformity)\n");
        let _ = writeln!(s, "Free posture: {}.\n", self.free_posture_note);
        if self.free_posture.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "The deformity is the lesioned rest minus the intact one: positive is more flexed \
             (an extension lag), negative more extended.\n"
        );
        let _ = writeln!(
            s,
            "| muscles | joint | intact (deg) | lesioned (deg) | deformity (deg) |"
        );
        let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: |");
        for r in &self.free_posture {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                r.muscles,
                r.joint,
                unsigned_zero(format!("{:.1}", r.intact_deg)),
                unsigned_zero(format!("{:.1}", r.lesioned_deg)),
                unsigned_zero(format!("{:+.1}", r.deformity_deg)).replace("+0.0", "0.0")
            );
        }
        s.push('\n');
    }

    fn forces_section(&self, s: &mut String, figures: &Figures) {
        let _ = writeln!(
            s,
            "## Tendon forces: medial tendon on P2, terminal tendon on P3 (N)\n"
        );
        let _ = writeln!(
            s,
            "| posture | muscles | medial intact | medial lesioned | change | terminal intact | terminal lesioned | change |"
        );
        let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |");
        for r in &self.patterns {
            let m = |x: &Option<Readings>| x.as_ref().map(|v| v.medial_n);
            let t = |x: &Option<Readings>| x.as_ref().map(|v| v.terminal_n);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.posture,
                r.pattern,
                num(m(&r.intact), 3),
                num(m(&r.lesioned), 3),
                change(m(&r.intact), m(&r.lesioned), 3),
                num(t(&r.intact), 3),
                num(t(&r.lesioned), 3),
                change(t(&r.intact), t(&r.lesioned), 3),
            );
        }
        if let Some(f) = &figures.tendon {
            let _ = writeln!(
                s,
                "\n![feasible tendon force sets, intact and lesioned]({f}.svg)\n\nThe points are the 16 patterns of the muscles (each at 0 or the load), the shaded area their convex hull: the tendon forces every combination can make.\n"
            );
        } else {
            s.push('\n');
        }
    }

    fn torques_section(&self, s: &mut String, figures: &Figures) {
        let _ = writeln!(s, "## Joint torques (N·mm, positive flexes)\n");
        let _ = writeln!(
            s,
            "| posture | muscles | MCP intact | MCP lesioned | PIP intact | PIP lesioned | DIP intact | DIP lesioned |"
        );
        let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |");
        for r in &self.patterns {
            let t = |x: &Option<Readings>, j: &str| {
                x.as_ref().and_then(|v| v.torques_nmm.get(j).copied())
            };
            let mut line = format!("| {} | {} |", r.posture, r.pattern);
            for j in ["mcp_flexion", "pip_flexion", "dip_flexion"] {
                let _ = write!(
                    line,
                    " {} | {} |",
                    num(t(&r.intact, j), 2),
                    num(t(&r.lesioned, j), 2)
                );
            }
            let _ = writeln!(s, "{line}");
        }
        if let Some(f) = &figures.torques {
            let _ = writeln!(s, "\n![joint torques, intact and lesioned]({f}.svg)\n");
        } else if figures.moment_arms.is_some() {
            let _ = writeln!(
                s,
                "\nEach muscle alone: its torque over its force is its moment arm, drawn below \
                 (\"Moment arms\").\n"
            );
        } else {
            s.push('\n');
        }
    }

    fn arms_section(&self, s: &mut String, figures: &Figures) {
        let _ = writeln!(
            s,
            "## Moment arms (mm, positive flexes; torque over force at equilibrium, each muscle alone at the load)\n"
        );
        let _ = writeln!(
            s,
            "| posture | muscle | joint | intact | lesioned | change | by excursion, intact | lesioned |"
        );
        let _ = writeln!(s, "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |");
        let adhered = self
            .lesions
            .effects
            .iter()
            .any(|e| matches!(e, Effect::Pinned { .. }));
        for r in &self.moment_arms {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.posture,
                r.muscle,
                r.joint,
                num(r.intact_mm, 2),
                num(r.lesioned_mm, 2),
                change(r.intact_mm, r.lesioned_mm, 2),
                num(r.intact_excursion_mm, 2),
                num(r.lesioned_excursion_mm, 2)
            );
        }
        if adhered {
            let _ = writeln!(
                s,
                "\nWith an adhesion the lesioned torque over force is not a moment arm alone: \
                 the adhered band, stuck to one bone and inserted on another, is stretched by \
                 the posture and adds its passive torque whatever the muscle pulls; the \
                 excursion arm is the path's geometry."
            );
        }
        if let Some(f) = &figures.moment_arms {
            let _ = writeln!(s, "\n![moment arms, intact and lesioned]({f}.svg)\n");
        } else {
            s.push('\n');
        }
    }

    fn feasible_section(&self, s: &mut String, figures: &Figures) {
        let _ = writeln!(s, "## Feasible sets\n");
        let _ = writeln!(
            s,
            "| posture | tendon area intact (N²) | lesioned | fingertip area intact (N²) | lesioned | full loading medial/terminal intact (N) | lesioned | angle to P3 intact (deg) | lesioned |"
        );
        let _ = writeln!(
            s,
            "| --- | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: |"
        );
        for r in &self.feasible {
            let full = |x: &Record| {
                x.full_loading.as_ref().map_or("-".into(), |f| {
                    format!("{:.2} / {:.2}", f.medial_n, f.terminal_n)
                })
            };
            let _ = writeln!(
                s,
                "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} |",
                r.posture,
                r.intact.tendon_area_n2,
                r.lesioned.tendon_area_n2,
                r.intact.fingertip_area_n2,
                r.lesioned.fingertip_area_n2,
                full(&r.intact),
                full(&r.lesioned),
                num(r.intact.full_loading_angle_deg, 1),
                num(r.lesioned.full_loading_angle_deg, 1)
            );
        }
        if let Some(f) = &figures.fingertip {
            let _ = writeln!(
                s,
                "\n![feasible fingertip force sets, intact and lesioned]({f}.svg)\n"
            );
        } else {
            s.push('\n');
        }
    }

    fn pictures_section(&self, s: &mut String, figures: &Figures) {
        if figures.pictures.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "## The networks at equilibrium under all muscles at {} N\n",
            self.load_n
        );
        for (posture, intact, lesioned) in &figures.pictures {
            let _ = writeln!(
                s,
                "**{posture}**, intact, then lesioned:\n\n![intact at {posture}]({intact}.png)\n\n![lesioned at {posture}]({lesioned}.png)\n"
            );
        }
    }
}
