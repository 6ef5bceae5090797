//! Applying lesions to a model: the lesioned model and a record of what was done to it.

use std::collections::{BTreeSet, HashMap, HashSet};

use serde::{Deserialize, Serialize};

use super::spec::Lesion;
use crate::error::ModelError;
use crate::network::{Layout, Loads, Model, ModelString, SpanLayout, StringLayout, assemble};
use crate::skeleton::{Body, Posture, SkeletonPose};

/// How far from its bone's shaft (mm, beyond the shaft's radius) a node of an adhered
/// structure may lie and still be pinned to it. A band on a joint head lies the head's
/// radius less the shaft's from the shaft (1.4 mm on the study's PIP head, 1.0 at the
/// DIP); scar tissue bridges that, not a gap of several millimetres.
pub const ADHESION_REACH_MM: f64 = 2.0;

/// A model with lesions applied, and what they did.
#[derive(Debug, Clone, PartialEq)]
pub struct Lesioned {
    /// The lesioned model (validated; its `source` names the lesions).
    pub model: Model,
    /// What was cut, changed, pinned, pruned and detached.
    pub record: LesionRecord,
}

/// What a list of lesions did to a model: the record every result computed on a lesioned
/// model carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LesionRecord {
    /// The lesions, in the order applied, as specs.
    pub lesions: Vec<Lesion>,
    /// The posture adhesions were pinned in (degrees); `None` when there is no adhesion.
    pub pinned_at: Option<Posture>,
    /// Every change to the network, in order.
    pub effects: Vec<Effect>,
    /// Muscles whose node no longer reaches a bone through the strings: their load path is
    /// removed, and a force asked of them is left out ([`Lesioned::loads`]).
    pub detached_muscles: Vec<String>,
}

impl LesionRecord {
    /// Whether a lesion pinned nodes to a bone (an adhesion): the lesioned model must then
    /// be solved whole, since the posture alone can stretch a band no loaded muscle pulls.
    pub fn has_adhesion(&self) -> bool {
        self.effects
            .iter()
            .any(|e| matches!(e, Effect::Pinned { .. }))
    }
}

/// One change a lesion made to the network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "effect", rename_all = "snake_case", deny_unknown_fields)]
pub enum Effect {
    /// A string cut: the span between two named nodes removed, the rest split in two.
    Cut {
        /// The lesion (spec).
        lesion: String,
        /// The string cut.
        string: String,
        /// The named nodes at the ends of the removed span.
        between: [String; 2],
        /// The strings left (`NAME.proximal`, before the cut along its path;
        /// `NAME.distal`, after it), with their rest lengths (mm).
        parts: Vec<(String, f64)>,
    },
    /// A string's end span removed: its end node was free, pulled by no muscle and on no
    /// other string, so the span could carry no tension.
    Trimmed {
        /// The string.
        string: String,
        /// The dangling node removed.
        node: String,
        /// The string's rest length after (mm).
        rest_length_mm: f64,
    },
    /// A string removed whole.
    Removed {
        /// The string.
        string: String,
        /// Why it carries nothing.
        reason: String,
    },
    /// A string's rest length changed (a lengthening).
    RestLength {
        /// The lesion (spec).
        lesion: String,
        /// The string.
        string: String,
        /// Before (mm).
        from_mm: f64,
        /// After (mm).
        to_mm: f64,
    },
    /// A string's Young's modulus changed (a weakening).
    YoungsModulus {
        /// The lesion (spec).
        lesion: String,
        /// The string.
        string: String,
        /// Before (MPa).
        from_mpa: f64,
        /// After (MPa).
        to_mpa: f64,
    },
    /// A named node fixed to a bone where it lay (an adhesion).
    Pinned {
        /// The lesion (spec).
        lesion: String,
        /// The node.
        node: String,
        /// The bone.
        bone: Body,
        /// Its distance from the bone's shaft, beyond the shaft's radius (mm).
        distance_mm: f64,
        /// Its position in the bone's frame (mm).
        local: [f64; 3],
    },
    /// A named node of an adhered structure left free: it lies over another bone.
    LeftFree {
        /// The lesion (spec).
        lesion: String,
        /// The node.
        node: String,
        /// The bone it lies over.
        over: Body,
    },
    /// A muscle detached: its node reaches no bone through the strings.
    Detached {
        /// The muscle.
        muscle: String,
    },
}

impl Lesioned {
    /// `loads` without the muscles the lesions detached (a muscle whose tendon no longer
    /// reaches a bone pulls nothing into the finger: its force is left out, which is
    /// exactly what it would transmit), and the names left out.
    pub fn loads(&self, loads: &Loads) -> (Loads, Vec<String>) {
        let mut kept = Loads::new();
        let mut left_out = Vec::new();
        for (m, f) in loads {
            if self.record.detached_muscles.contains(m) {
                left_out.push(m.clone());
            } else {
                kept.insert(m.clone(), *f);
            }
        }
        (kept, left_out)
    }
}

/// Applies `lesions`, in order, to `model`; adhesions pin their nodes where the model's
/// unloaded drape at `at` puts them (see [`Lesion::Adhere`]).
///
/// - **rupture**: the cut at its fraction of the string's drape length (at the model's
///   reference posture) falls in a span between two named nodes; that span goes and the
///   string becomes `NAME.proximal` and `NAME.distal` (a part of a single node goes), the
///   rest length shared by drape length as the layout shares it (every element keeps its
///   rest length and stiffness). Then what no longer holds is pruned, until nothing
///   changes: an end span whose end node is free, pulled by no muscle and on no other
///   string is dangling (a tension-only string with a free end is slack); a connected part
///   of the network that reaches no fixed node carries nothing and goes with its muscles,
///   which are recorded as detached.
/// - **lengthen**: the rest length of every matched string grows by the given mm (a string
///   given by a pre-strain has its rest length computed first); element counts stay, so
///   each element's rest length grows in proportion.
/// - **weaken**: every matched string's Young's modulus is scaled.
/// - **adhere**: every named node of the structure that lies over the bone (whose nearest
///   bone axis is that bone's) and is not already fixed or a muscle's is fixed to the bone
///   at its place in the unloaded drape at `at`, in the bone's frame. Unloaded, because an
///   adhesion forms where the tissue rests while it heals (a finger splinted at `at`), and
///   so that the lesioned model is a function of the model, the lesions and `at` alone. A
///   node over the bone farther than [`ADHESION_REACH_MM`] from its shaft is an error, and
///   so is a structure with no node over the bone.
///
/// A structure name matches every string of that structure, or one string by its name;
/// an unknown name is an error that lists the close names. The result is validated as a
/// model file is.
pub fn apply(model: &Model, lesions: &[Lesion], at: Posture) -> Result<Lesioned, ModelError> {
    let mut record = LesionRecord {
        lesions: lesions.to_vec(),
        pinned_at: lesions
            .iter()
            .any(|l| matches!(l, Lesion::Adhere { .. }))
            .then_some(at),
        effects: Vec::new(),
        detached_muscles: Vec::new(),
    };
    let mut out = model.clone();
    for lesion in lesions {
        out = apply_one(&out, lesion, at, &mut record)?;
    }
    if !lesions.is_empty() {
        let specs: Vec<String> = lesions.iter().map(ToString::to_string).collect();
        out.source = format!("{} with lesions {}", model.source, specs.join(", "));
    }
    out.validate()
        .map_err(|e| lesion_error(model, &lesions_text(lesions), e.to_string()))?;
    Ok(Lesioned { model: out, record })
}

fn lesions_text(lesions: &[Lesion]) -> String {
    lesions
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

fn lesion_error(model: &Model, spec: &str, message: String) -> ModelError {
    ModelError::invalid(&model.source, format!("lesion {spec}"), message)
}

/// The indices of the strings `name` matches: every string of the structure `name`, or the
/// string of that name.
pub fn matched_strings(model: &Model, name: &str) -> Option<Vec<usize>> {
    let f = &model.file;
    let by_structure: Vec<usize> = (0..f.strings.len())
        .filter(|&i| f.strings[i].structure == name)
        .collect();
    if !by_structure.is_empty() {
        return Some(by_structure);
    }
    model.string_index(name).map(|i| vec![i])
}

/// The model's structure and string names closest to `name` (sharing a word with it, or
/// within a few edits), or every structure when none is close.
fn close_names(model: &Model, name: &str) -> String {
    let structures: BTreeSet<&str> = model
        .file
        .strings
        .iter()
        .map(|s| s.structure.as_str())
        .collect();
    let strings = model.file.strings.iter().map(|s| s.name.as_str());
    let words: Vec<&str> = name.split(['_', '.']).filter(|w| w.len() > 2).collect();
    let close: BTreeSet<&str> = structures
        .iter()
        .copied()
        .chain(strings)
        .filter(|c| {
            edit_distance(c, name) <= 3 || words.iter().any(|w| c.contains(w)) && c.len() < 48
        })
        .collect();
    if close.is_empty() || close.len() > 12 {
        let all: Vec<&str> = structures.into_iter().collect();
        format!("the model's structures are {}", all.join(", "))
    } else {
        let close: Vec<&str> = close.into_iter().collect();
        format!("close names: {}", close.join(", "))
    }
}

/// Levenshtein distance between two names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

fn apply_one(
    model: &Model,
    lesion: &Lesion,
    at: Posture,
    record: &mut LesionRecord,
) -> Result<Model, ModelError> {
    let spec = lesion.to_string();
    let Some(targets) = matched_strings(model, lesion.structure()) else {
        return Err(lesion_error(
            model,
            &spec,
            format!(
                "the model has no structure or string named {:?} ({})",
                lesion.structure(),
                close_names(model, lesion.structure())
            ),
        ));
    };
    let mut out = model.clone();
    match lesion {
        Lesion::Rupture { fraction, .. } => {
            let mut strings = Vec::new();
            let mut layouts = Vec::new();
            for (i, (s, l)) in model
                .file
                .strings
                .iter()
                .zip(&model.layout.strings)
                .enumerate()
            {
                if !targets.contains(&i) {
                    strings.push(s.clone());
                    layouts.push(l.clone());
                    continue;
                }
                let c = cut_span(l, *fraction);
                let mut parts = Vec::new();
                for (range, suffix) in [(0..c, "proximal"), (c + 1..l.spans.len(), "distal")] {
                    if let Some((ps, pl)) = part(s, l, range, suffix) {
                        parts.push((ps.name.clone(), pl.rest_length));
                        strings.push(ps);
                        layouts.push(pl);
                    }
                }
                record.effects.push(Effect::Cut {
                    lesion: spec.clone(),
                    string: s.name.clone(),
                    between: [s.path[c].clone(), s.path[c + 1].clone()],
                    parts,
                });
            }
            out.file.strings = strings;
            out.layout = Layout { strings: layouts };
            prune(&mut out, record);
        }
        Lesion::Lengthen { mm, .. } => {
            for &i in &targets {
                let (s, l) = (&mut out.file.strings[i], &mut out.layout.strings[i]);
                let from = l.rest_length;
                l.rest_length = from + mm;
                s.rest_length = Some(l.rest_length);
                s.pre_strain = None;
                record.effects.push(Effect::RestLength {
                    lesion: spec.clone(),
                    string: s.name.clone(),
                    from_mm: from,
                    to_mm: l.rest_length,
                });
            }
        }
        Lesion::Weaken { factor, .. } => {
            for &i in &targets {
                let s = &mut out.file.strings[i];
                let from = s.youngs_modulus;
                s.youngs_modulus = from * factor;
                record.effects.push(Effect::YoungsModulus {
                    lesion: spec.clone(),
                    string: s.name.clone(),
                    from_mpa: from,
                    to_mpa: s.youngs_modulus,
                });
            }
        }
        Lesion::Adhere { bone, .. } => adhere(&mut out, &targets, *bone, at, &spec, record)?,
    }
    out.validate()
        .map_err(|e| lesion_error(model, &spec, e.to_string()))?;
    Ok(out)
}

/// The span of `l` that holds the point at `fraction` of its drape length.
fn cut_span(l: &StringLayout, fraction: f64) -> usize {
    let mut cumulative = 0.0;
    for (k, span) in l.spans.iter().enumerate() {
        cumulative += span.fraction;
        if fraction < cumulative {
            return k;
        }
    }
    l.spans.len() - 1
}

/// The part of string `s` made of its spans `range` (none when the range is empty), named
/// `NAME.suffix`, with its share of the rest and drape lengths.
fn part(
    s: &ModelString,
    l: &StringLayout,
    range: std::ops::Range<usize>,
    suffix: &str,
) -> Option<(ModelString, StringLayout)> {
    if range.is_empty() {
        return None;
    }
    let share: f64 = l.spans[range.clone()].iter().map(|sp| sp.fraction).sum();
    let spans: Vec<SpanLayout> = l.spans[range.clone()]
        .iter()
        .map(|sp| SpanLayout {
            fraction: sp.fraction / share,
            elements: sp.elements,
        })
        .collect();
    let layout = StringLayout {
        rest_length: l.rest_length * share,
        drape_length: l.drape_length * share,
        spans,
    };
    let string = ModelString {
        name: format!("{}.{suffix}", s.name),
        path: s.path[range.start..=range.end].to_vec(),
        rest_length: Some(layout.rest_length),
        pre_strain: None,
        note: format!("the {suffix} part of {} after a rupture", s.name),
        ..s.clone()
    };
    Some((string, layout))
}

/// Removes dangling end spans and the parts of the network that reach no fixed node, until
/// nothing changes; then the nodes no string uses and the muscles they held.
fn prune(model: &mut Model, record: &mut LesionRecord) {
    let fixed: HashSet<String> = model
        .file
        .nodes
        .iter()
        .filter(|n| n.fixed)
        .map(|n| n.name.clone())
        .collect();
    let muscle_nodes: HashSet<String> = model.file.muscles.iter().map(|m| m.node.clone()).collect();
    loop {
        let mut changed = false;
        // Dangling ends.
        let mut count: HashMap<String, usize> = HashMap::new();
        for s in &model.file.strings {
            let distinct: BTreeSet<&String> = s.path.iter().collect();
            for n in distinct {
                *count.entry(n.clone()).or_default() += 1;
            }
        }
        let dangling =
            |n: &String| !fixed.contains(n) && !muscle_nodes.contains(n) && count[n] == 1;
        for (s, l) in model
            .file
            .strings
            .iter_mut()
            .zip(model.layout.strings.iter_mut())
        {
            for at_start in [false, true] {
                loop {
                    if s.path.len() < 2 {
                        break;
                    }
                    let end = if at_start {
                        s.path[0].clone()
                    } else {
                        s.path[s.path.len() - 1].clone()
                    };
                    if !dangling(&end) || s.path.iter().filter(|n| **n == end).count() > 1 {
                        break;
                    }
                    let span = if at_start {
                        s.path.remove(0);
                        l.spans.remove(0)
                    } else {
                        s.path.pop();
                        l.spans.pop().expect("a span per pair of nodes")
                    };
                    let share = 1.0 - span.fraction;
                    if s.path.len() >= 2 {
                        let total: f64 = l.spans.iter().map(|sp| sp.fraction).sum();
                        for sp in &mut l.spans {
                            sp.fraction /= total;
                        }
                        l.rest_length *= share;
                        l.drape_length *= share;
                        s.rest_length = Some(l.rest_length);
                        s.pre_strain = None;
                    }
                    record.effects.push(Effect::Trimmed {
                        string: s.name.clone(),
                        node: end,
                        rest_length_mm: if s.path.len() >= 2 {
                            l.rest_length
                        } else {
                            0.0
                        },
                    });
                    changed = true;
                }
            }
        }
        for s in model.file.strings.iter().filter(|s| s.path.len() < 2) {
            record.effects.push(Effect::Removed {
                string: s.name.clone(),
                reason: "every span of it dangled".into(),
            });
        }
        retain_strings(model, |s| s.path.len() >= 2);
        // Parts that reach no fixed node.
        let mut index: HashMap<&str, usize> = HashMap::new();
        for s in &model.file.strings {
            for n in &s.path {
                let k = index.len();
                index.entry(n.as_str()).or_insert(k);
            }
        }
        let mut parent: Vec<usize> = (0..index.len()).collect();
        fn find(p: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while p[r] != r {
                r = p[r];
            }
            p[i] = r;
            r
        }
        for s in &model.file.strings {
            let a = index[s.path[0].as_str()];
            for n in &s.path[1..] {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, index[n.as_str()]));
                parent[ra] = rb;
            }
        }
        let mut anchored: HashSet<usize> = HashSet::new();
        for (n, &i) in &index {
            if fixed.contains(*n) {
                anchored.insert(find(&mut parent, i));
            }
        }
        let floating: Vec<String> = model
            .file
            .strings
            .iter()
            .filter(|s| !anchored.contains(&find(&mut parent, index[s.path[0].as_str()])))
            .map(|s| s.name.clone())
            .collect();
        if !floating.is_empty() {
            for name in &floating {
                record.effects.push(Effect::Removed {
                    string: name.clone(),
                    reason: "its part of the network reaches no fixed node, so it carries \
                             nothing"
                        .into(),
                });
            }
            retain_strings(model, |s| !floating.contains(&s.name));
            changed = true;
        }
        if !changed {
            break;
        }
    }
    let used: HashSet<String> = model
        .file
        .strings
        .iter()
        .flat_map(|s| s.path.iter().cloned())
        .collect();
    model.file.nodes.retain(|n| used.contains(&n.name));
    for m in &model.file.muscles {
        if !used.contains(&m.node) {
            record.effects.push(Effect::Detached {
                muscle: m.name.clone(),
            });
            record.detached_muscles.push(m.name.clone());
        }
    }
    model.file.muscles.retain(|m| used.contains(&m.node));
}

/// Keeps the strings (and their layouts) for which `keep` holds.
fn retain_strings(model: &mut Model, keep: impl Fn(&ModelString) -> bool) {
    let flags: Vec<bool> = model.file.strings.iter().map(&keep).collect();
    model.retain_strings(&flags);
}

/// Pins the named nodes of the strings `targets` that lie over `bone` (see [`apply`]).
fn adhere(
    model: &mut Model,
    targets: &[usize],
    bone: Body,
    at: Posture,
    spec: &str,
    record: &mut LesionRecord,
) -> Result<(), ModelError> {
    let drape = assemble(model, at, &Loads::new())?;
    let pose = SkeletonPose::new(&model.skeleton, at);
    let dims = *model.skeleton.dims(bone).expect("a bone");
    let muscle_nodes: HashSet<&str> = model.file.muscles.iter().map(|m| m.node.as_str()).collect();
    let node_index: HashMap<&str, usize> = model
        .file
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.name.as_str(), i))
        .collect();
    let mut seen = HashSet::new();
    let mut pins = Vec::new();
    let mut free = Vec::new();
    for &t in targets {
        for name in &model.file.strings[t].path {
            let i = node_index[name.as_str()];
            let n = &model.file.nodes[i];
            if n.fixed || muscle_nodes.contains(name.as_str()) || !seen.insert(i) {
                continue;
            }
            let p = nalgebra::Point3::from(drape.nodes[i].position);
            let (over, _, _) = pose.nearest_bone(&p);
            if over != bone {
                free.push((name.clone(), over));
                continue;
            }
            let q = pose.pose(bone).inverse_transform_point(&p);
            let (lo, hi) = if bone == Body::Metacarpal {
                (-dims.length, 0.0)
            } else {
                (0.0, dims.length)
            };
            let foot = nalgebra::Point3::new(q.x.clamp(lo, hi), 0.0, 0.0);
            let distance = (q - foot).norm() - dims.radius;
            if distance > ADHESION_REACH_MM {
                return Err(lesion_error(
                    model,
                    spec,
                    format!(
                        "node {name:?} lies over the bone `{bone}` but {distance:.1} mm from its \
                         shaft at MCP {}, PIP {}, DIP {} deg: an adhesion joins tissue to \
                         the bone it lies on (within {ADHESION_REACH_MM} mm)",
                        at.mcp, at.pip, at.dip
                    ),
                ));
            }
            pins.push((i, [q.x, q.y, q.z], distance));
        }
    }
    if pins.is_empty() {
        let over: Vec<String> = free
            .iter()
            .map(|(n, b)| format!("{n} over `{b}`"))
            .collect();
        return Err(lesion_error(
            model,
            spec,
            format!(
                "no free node of it lies over the bone `{bone}` at MCP {}, PIP {}, DIP {} deg \
                 (its nodes: {})",
                at.mcp,
                at.pip,
                at.dip,
                if over.is_empty() {
                    "none free".to_string()
                } else {
                    over.join(", ")
                }
            ),
        ));
    }
    for (i, local, distance) in pins {
        let n = &mut model.file.nodes[i];
        n.body = bone;
        n.local = local;
        n.fixed = true;
        n.note = format!("{} (pinned to the {bone} by {spec})", n.note);
        record.effects.push(Effect::Pinned {
            lesion: spec.to_string(),
            node: n.name.clone(),
            bone,
            distance_mm: distance,
            local,
        });
    }
    for (node, over) in free {
        record.effects.push(Effect::LeftFree {
            lesion: spec.to_string(),
            node,
            over,
        });
    }
    Ok(())
}
