//! A scene at equilibrium laid out as a [`Picture`]: the bones' outlines, the elements with
//! their structures and tensions, the fixed nodes, the muscles and the bone labels, in both
//! views, each painted far to near.
//!
//! Fixed nodes far outside the finger (anchors that some models use to hold strings
//! sideways) are left out of a view's extent, and their strings are cut at the frame.

use std::path::Path;

use extensor_model::geometry::Shape;
use extensor_model::skeleton::Posture;
use extensor_model::{Equilibrium, Method, Scene};

use super::geometry::{Bounds, P2, View, cylinder_outline, sphere_outline};
use super::{Item, MuscleMark, Panel, Picture, StructureInfo};
use crate::plot::numbers::format_force;
use crate::plot::palette::legend_rank;

/// Fixed nodes farther than this (mm) outside the box of the bones and free nodes are far
/// anchors (see [`build_picture`]).
pub const NEAR_MM: f64 = 30.0;

/// Which nodes are far anchors: fixed, and more than [`NEAR_MM`] outside the 3-D box of the
/// obstacles and the free nodes.
pub(crate) fn far_anchors(scene: &Scene, pos: &[[f64; 3]]) -> Vec<bool> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3], r: f64| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] - r);
            hi[k] = hi[k].max(p[k] + r);
        }
    };
    for o in &scene.obstacles {
        match &o.shape {
            Shape::Sphere { center, radius } => grow(*center, *radius),
            Shape::Cylinder { start, end, radius } => {
                grow(*start, *radius);
                grow(*end, *radius);
            }
        }
    }
    for (n, p) in scene.nodes.iter().zip(pos) {
        if !n.fixed {
            grow(*p, 0.0);
        }
    }
    if lo[0] > hi[0] {
        return vec![false; pos.len()];
    }
    scene
        .nodes
        .iter()
        .zip(pos)
        .map(|(n, p)| n.fixed && (0..3).any(|k| p[k] < lo[k] - NEAR_MM || p[k] > hi[k] + NEAR_MM))
        .collect()
}

/// Short labels for the obstacles the skeleton names.
pub(crate) fn obstacle_label(name: &str) -> Option<String> {
    let fixed = match name {
        "mcp_head" => "MCP",
        "pip_head" => "PIP",
        "dip_head" => "DIP",
        "metacarpal_shaft" => "MC",
        "proximal_shaft" => "P1",
        "middle_shaft" => "P2",
        "distal_shaft" => "P3",
        _ => "",
    };
    if !fixed.is_empty() {
        return Some(fixed.to_string());
    }
    name.strip_prefix("pulley_").map(str::to_string)
}

/// Lays a scene out in both views with every node at `pos` (mm) and element tensions
/// `tensions` (N; an equilibrium's).
pub fn build_picture(
    scene: &Scene,
    pos: &[[f64; 3]],
    tensions: &[f64],
    title: Vec<String>,
) -> Picture {
    let max_tension = tensions.iter().copied().fold(0.0_f64, f64::max);
    let (structures, element_structure) = structures_of(scene, tensions);
    // Some models hold strings sideways with fixed anchors hundreds of mm away; they would
    // shrink the finger to a dot. A fixed node farther than NEAR_MM (in 3-D) outside the box
    // of the bones and free nodes is such an anchor: it is neither marked nor counted in a
    // view's extent, and its strings are cut at the frame.
    let far = far_anchors(scene, pos);
    let panels = View::ALL
        .iter()
        .map(|&view| build_panel(view, scene, pos, tensions, &element_structure, &far))
        .collect();
    Picture {
        title,
        panels,
        structures,
        max_tension,
        loads: scene
            .loads
            .iter()
            .map(|l| (l.muscle.clone(), l.force, l.origin))
            .collect(),
    }
}

/// The structures of a scene in legend order, with their element counts and largest
/// tensions (N), and the index of each element's structure in that list.
fn structures_of(scene: &Scene, tensions: &[f64]) -> (Vec<StructureInfo>, Vec<usize>) {
    let mut names: Vec<String> = scene.elements.iter().map(|e| e.structure.clone()).collect();
    names.sort_by_key(|n| legend_rank(n));
    names.dedup();
    let mut structures: Vec<StructureInfo> = names
        .iter()
        .map(|n| StructureInfo {
            name: n.clone(),
            elements: 0,
            max_tension: 0.0,
        })
        .collect();
    let index_of = |n: &str| names.iter().position(|x| x == n).expect("listed");
    let element_structure: Vec<usize> = scene
        .elements
        .iter()
        .map(|e| index_of(&e.structure))
        .collect();
    for (i, &s) in element_structure.iter().enumerate() {
        structures[s].elements += 1;
        structures[s].max_tension = structures[s].max_tension.max(tensions[i]);
    }
    (structures, element_structure)
}

/// An obstacle's outline in `view` and the global point (mm) its label goes at.
fn obstacle_outline(view: View, shape: &Shape) -> (Vec<P2>, [f64; 3]) {
    match shape {
        Shape::Sphere { center, radius } => (sphere_outline(view, *center, *radius), *center),
        Shape::Cylinder { start, end, radius } => (
            cylinder_outline(view, *start, *end, *radius),
            [
                0.5 * (start[0] + end[0]),
                0.5 * (start[1] + end[1]),
                0.5 * (start[2] + end[2]),
            ],
        ),
    }
}

/// One view of the scene: bones and elements sorted far to near, the fixed nodes that are not
/// far anchors (`far`), the muscles, the bone labels and the extent.
fn build_panel(
    view: View,
    scene: &Scene,
    pos: &[[f64; 3]],
    tensions: &[f64],
    element_structure: &[usize],
    far: &[bool],
) -> Panel {
    // (depth, drawn-after-bones-at-equal-depth, item)
    let mut items: Vec<(f64, u8, Item)> = Vec::new();
    let mut bounds = Bounds::empty();
    let mut labels = Vec::new();
    for o in &scene.obstacles {
        let (outline, center) = obstacle_outline(view, &o.shape);
        outline.iter().for_each(|&p| bounds.include(p));
        if let Some(l) = obstacle_label(&o.name) {
            labels.push((l, view.project(center)));
        }
        let pulley = o.name.starts_with("pulley");
        items.push((view.depth(center), 0, Item::Bone { outline, pulley }));
    }
    // Every free node, and the fixed nodes that are not far anchors.
    for (i, p) in pos.iter().enumerate() {
        if !far[i] {
            bounds.include(view.project(*p));
        }
    }
    for (i, e) in scene.elements.iter().enumerate() {
        let (pa, pb) = (pos[e.a], pos[e.b]);
        let depth = 0.5 * (view.depth(pa) + view.depth(pb));
        let segment = Item::Segment {
            a: view.project(pa),
            b: view.project(pb),
            structure: element_structure[i],
            tension: tensions[i],
        };
        items.push((depth, 1, segment));
    }
    items.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let fixed = scene
        .nodes
        .iter()
        .zip(pos)
        .zip(far)
        .filter(|((n, _), far)| n.fixed && !**far)
        .map(|((_, p), _)| view.project(*p))
        .collect();
    let muscles = scene
        .loads
        .iter()
        .map(|l| MuscleMark {
            name: l.muscle.clone(),
            force: l.force,
            node: view.project(pos[l.node]),
            origin: view.project(l.origin),
        })
        .collect();
    Panel {
        view,
        items: items.into_iter().map(|(_, _, it)| it).collect(),
        fixed,
        muscles,
        labels,
        off_view: far.iter().filter(|&&f| f).count(),
        bounds: if bounds.is_empty() {
            Bounds {
                x0: -10.0,
                x1: 10.0,
                y0: -10.0,
                y1: 10.0,
            }
        } else {
            bounds.padded(6.0).with_min_height(30.0)
        },
    }
}

/// The title line of the loads: the active muscles with their forces, how many are idle, and
/// the parameter file if one was given.
pub(crate) fn loads_line(scene: &Scene, params: Option<&Path>) -> String {
    let mut active: Vec<String> = scene
        .loads
        .iter()
        .filter(|l| l.force > 0.0)
        .map(|l| format!("{} {}", l.muscle, format_force(l.force)))
        .collect();
    if active.is_empty() {
        active.push("none".into());
    }
    let idle = scene.loads.iter().filter(|l| l.force == 0.0).count();
    let mut loads_line = format!("Loads: {}", active.join(", "));
    if idle > 0 && active[0] != "none" {
        loads_line.push_str(&format!(" (the other {idle} muscles 0 N)"));
    }
    if let Some(p) = params {
        loads_line.push_str(&format!("; parameters: {}", p.display()));
    }
    loads_line
}

/// What a picture's title says besides the equilibrium's own figures.
pub struct Caption<'a> {
    /// The model's name.
    pub model: &'a str,
    /// The posture as the user named it (`mid-flexion`, `45,45,10`).
    pub posture_label: &'a str,
    /// The posture's angles (degrees).
    pub posture: Posture,
    /// The parameter file, if one was applied.
    pub params: Option<&'a Path>,
    /// A further part of the loads line (e.g. the lesions).
    pub extra: Option<&'a str>,
    /// The solver's tolerance (N).
    pub tolerance_n: f64,
}

/// The picture of `eq`, the equilibrium of `scene`, titled with the model, the posture, the
/// loads and the solver's figures.
pub fn of_equilibrium(scene: &Scene, eq: &Equilibrium, caption: &Caption) -> Picture {
    let posture = caption.posture;
    let max_tension = eq.readout.tensions.iter().copied().fold(0.0_f64, f64::max);
    let title = vec![
        format!(
            "{} at {} (MCP {}°, PIP {}°, DIP {}°, MCP ab/adduction {}°)",
            caption.model,
            caption.posture_label,
            posture.mcp,
            posture.pip,
            posture.dip,
            posture.abd
        ),
        match caption.extra {
            Some(extra) => format!("{}; {extra}", loads_line(scene, caption.params)),
            None => loads_line(scene, caption.params),
        },
        format!(
            "Equilibrium: {}, {} iterations, max residual {:.2e} N (tolerance {:.0e} N); \
             {} nodes ({} fixed), {} elements; largest tension {}",
            match eq.minimum.method {
                Method::Newton => "Newton",
                Method::Lbfgs => "L-BFGS",
            },
            eq.minimum.iterations,
            eq.minimum.max_residual,
            caption.tolerance_n,
            scene.nodes.len(),
            scene.nodes.iter().filter(|n| n.fixed).count(),
            scene.elements.len(),
            format_force(max_tension)
        ),
    ];
    let positions: Vec<[f64; 3]> = eq.positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    build_picture(scene, &positions, &eq.readout.tensions, title)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint head with one string over its dorsal side and one under its palmar side.
    fn two_string_scene() -> Scene {
        Scene::from_json(
            r#"{"schema": "extensor-scene/1", "kappa": 1000.0,
                "nodes": [
                  {"name": "d0", "position": [-3, 6, 0], "fixed": true},
                  {"name": "d1", "position": [3, 6, 0], "fixed": true},
                  {"name": "p0", "position": [-3, -6, 1], "fixed": true},
                  {"name": "p1", "position": [3, -6, 1], "fixed": true}],
                "elements": [
                  {"structure": "extensor_medial_band", "a": 0, "b": 1,
                   "rest_length": 5.0, "stiffness": 1.0},
                  {"structure": "fdp", "a": 2, "b": 3, "rest_length": 5.0, "stiffness": 1.0}],
                "obstacles": [{"name": "mcp_head", "body": "metacarpal", "shape": "sphere",
                               "center": [0, 0, 0], "radius": 5.0}],
                "contacts": [], "loads": []}"#,
        )
        .expect("valid scene")
    }

    #[test]
    fn views_are_painted_far_to_near() {
        let scene = two_string_scene();
        let pos: Vec<[f64; 3]> = scene.nodes.iter().map(|n| n.position).collect();
        let pic = build_picture(&scene, &pos, &[1.0, 0.0], vec!["t".into()]);
        assert_eq!(pic.max_tension, 1.0);
        let kinds = |p: &Panel| -> Vec<&str> {
            p.items
                .iter()
                .map(|it| match it {
                    Item::Bone { .. } => "bone",
                    Item::Segment { structure, .. } => &pic.structures[*structure].name,
                })
                .collect()
        };
        // From the dorsal side the flexor is behind the head and the band in front of it.
        assert_eq!(pic.panels[0].view, View::Dorsal);
        assert_eq!(
            kinds(&pic.panels[0]),
            ["fdp", "bone", "extensor_medial_band"]
        );
        // From the ulnar side the band (z = 0) ties with the head and is drawn after it;
        // the flexor (z = 1) is nearer.
        assert_eq!(
            kinds(&pic.panels[1]),
            ["bone", "extensor_medial_band", "fdp"]
        );
        // The lateral panel holds the head (radius 5) and the nodes at y = +-6, plus the
        // 6 mm margin: x within +-11, y within +-12, grown about its centre to the 30 mm
        // minimum height.
        for panel in &pic.panels {
            let b = panel.bounds;
            assert!(
                (b.x0 + 11.0).abs() < 1e-9 && (b.x1 - 11.0).abs() < 1e-9,
                "{b:?}"
            );
            assert!(
                (b.y0 + 15.0).abs() < 1e-9 && (b.y1 - 15.0).abs() < 1e-9,
                "{b:?}"
            );
        }
        // The structures are listed in legend order, with their largest tensions.
        assert_eq!(pic.structures[0].name, "extensor_medial_band");
        assert_eq!(pic.structures[1].max_tension, 0.0);
    }

    #[test]
    fn far_anchors_do_not_stretch_the_view() {
        let mut scene = two_string_scene();
        // A restraint from the band's node to an anchor 400 mm to the ulnar side.
        scene.nodes.push(extensor_model::scene::SceneNode {
            name: "anchor".into(),
            position: [0.0, 6.0, 400.0],
            fixed: true,
            body: Some("proximal".into()),
        });
        let mut e = scene.elements[0].clone();
        (e.structure, e.b) = ("sagittal_band".into(), 4);
        scene.elements.push(e);
        let pos: Vec<[f64; 3]> = scene.nodes.iter().map(|n| n.position).collect();
        let pic = build_picture(&scene, &pos, &[1.0, 0.0, 0.5], vec!["t".into()]);
        // The anchor is 400 mm away: left out of both views, though from the side it
        // would project onto the head.
        for panel in &pic.panels {
            assert_eq!(panel.off_view, 1);
            assert_eq!(panel.fixed.len(), 4);
            assert!(panel.bounds.y0 > -20.0, "{:?}", panel.bounds);
        }
        assert_eq!(
            far_anchors(&scene, &pos),
            [false, false, false, false, true]
        );
    }

    #[test]
    fn labels_name_joints_and_pulleys() {
        assert_eq!(obstacle_label("pip_head").as_deref(), Some("PIP"));
        assert_eq!(obstacle_label("pulley_b").as_deref(), Some("b"));
        assert_eq!(obstacle_label("fingertip_cap"), None);
    }
}
