use std::collections::{BTreeMap, BTreeSet, HashMap};

use nalgebra::Point3;

use super::Model;
use crate::error::ModelError;
use crate::geometry::Shape;
use crate::scene::{
    Scene, SceneElement, SceneFingertip, SceneJoint, SceneLoad, SceneNode, SceneObstacle,
};
use crate::skeleton::{Posture, SkeletonPose};

/// Muscle forces by muscle name (N). Muscles of the model that are not named pull with 0 N.
pub type Loads = BTreeMap<String, f64>;

/// Clearance left between a draped node and the surface it is pushed out to (mm).
const DRAPE_CLEARANCE: f64 = 0.01;

/// Flattens a model at a posture, with the given muscle forces, into a scene.
///
/// Rest lengths and element counts come from the model's [`super::Layout`]: they do not
/// depend on the posture, and the interior nodes start on the drape at `posture`. Errors
/// name the muscle or the posture at fault.
pub fn assemble(model: &Model, posture: Posture, loads: &Loads) -> Result<Scene, ModelError> {
    let f = &model.file;
    for (name, &force) in loads {
        if !f.muscles.iter().any(|m| &m.name == name) {
            let known: Vec<&str> = f.muscles.iter().map(|m| m.name.as_str()).collect();
            return Err(ModelError::invalid(
                &model.source,
                format!("muscle {name:?}"),
                format!("not in the model (it has {})", known.join(", ")),
            ));
        }
        if !(force.is_finite() && force >= 0.0) {
            return Err(ModelError::invalid(
                &model.source,
                format!("muscle {name:?}"),
                format!("force must be finite and >= 0 N, is {force}"),
            ));
        }
    }
    posture
        .check()
        .map_err(|m| ModelError::invalid(&model.source, "posture", m))?;
    let pose = SkeletonPose::new(&model.skeleton, posture);
    let local_obstacles = model.skeleton.local_obstacles();
    let place = |p: &SkeletonPose| -> Vec<Shape> {
        local_obstacles
            .iter()
            .map(|(_, body, shape)| shape.transformed(p.pose(*body)))
            .collect()
    };
    let shapes = place(&pose);
    let obstacle_index: HashMap<&str, usize> = local_obstacles
        .iter()
        .enumerate()
        .map(|(i, (n, _, _))| (n.as_str(), i))
        .collect();

    let mut nodes: Vec<SceneNode> = Vec::new();
    let mut node_index: HashMap<&str, usize> = HashMap::new();
    for n in &f.nodes {
        let p = pose.to_global(n.body, &n.local);
        node_index.insert(n.name.as_str(), nodes.len());
        nodes.push(SceneNode {
            name: n.name.clone(),
            position: p.into(),
            fixed: n.fixed,
            body: n.fixed.then(|| n.body.name().to_string()),
        });
    }
    // A free named node is only a starting guess: push it out of the obstacles its strings
    // touch, so that the drape starts outside the bones.
    for n in f.nodes.iter().filter(|n| !n.fixed) {
        let mut touched: BTreeSet<usize> = BTreeSet::new();
        for s in f.strings.iter().filter(|s| s.path.contains(&n.name)) {
            match &s.obstacles {
                Some(list) => touched.extend(list.iter().map(|o| obstacle_index[o.as_str()])),
                None => touched.extend(0..local_obstacles.len()),
            }
        }
        let obs: Vec<&Shape> = touched.iter().map(|&i| &shapes[i]).collect();
        let i = node_index[n.name.as_str()];
        nodes[i].position = push_out(Point3::from(nodes[i].position), &obs).into();
    }
    let mut contacts_of: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); nodes.len()];
    let mut elements = Vec::new();
    for (s, layout) in f.strings.iter().zip(&model.layout.strings) {
        let obstacles: Vec<usize> = match &s.obstacles {
            Some(list) => list.iter().map(|o| obstacle_index[o.as_str()]).collect(),
            None => (0..local_obstacles.len()).collect(),
        };
        let cur_obs: Vec<&Shape> = obstacles.iter().map(|&i| &shapes[i]).collect();
        let mut interior_count = 0;
        for (span, w) in s.path.windows(2).enumerate() {
            let n_el = layout.spans[span].elements;
            let (rest, stiffness) = layout.element(span, s.youngs_modulus, s.area);
            let ia = node_index[w[0].as_str()];
            let ib = node_index[w[1].as_str()];
            let pa = Point3::from(nodes[ia].position);
            let pb = Point3::from(nodes[ib].position);
            let interior = drape(pa, pb, n_el, &cur_obs);
            let mut chain = vec![ia];
            for p in interior {
                interior_count += 1;
                chain.push(nodes.len());
                nodes.push(SceneNode {
                    name: format!("{}.{interior_count}", s.name),
                    position: p.into(),
                    fixed: false,
                    body: None,
                });
                contacts_of.push(BTreeSet::new());
            }
            chain.push(ib);
            for w in chain.windows(2) {
                elements.push(SceneElement {
                    structure: s.structure.clone(),
                    a: w[0],
                    b: w[1],
                    rest_length: rest,
                    stiffness,
                    fiber: s.fiber,
                    string: Some(s.name.clone()),
                });
            }
            for &i in &chain {
                if !nodes[i].fixed {
                    contacts_of[i].extend(obstacles.iter().copied());
                }
            }
        }
    }
    let contacts = contacts_of
        .iter()
        .enumerate()
        .flat_map(|(n, set)| set.iter().map(move |&o| [n, o]))
        .collect();
    let scene_loads = f
        .muscles
        .iter()
        .map(|m| SceneLoad {
            muscle: m.name.clone(),
            node: node_index[m.node.as_str()],
            force: loads.get(&m.name).copied().unwrap_or(0.0),
            origin: m.origin,
        })
        .collect();
    let obstacles = local_obstacles
        .iter()
        .zip(shapes)
        .map(|((name, body, _), shape)| SceneObstacle {
            name: name.clone(),
            body: body.name().to_string(),
            shape,
        })
        .collect();
    let joints = pose
        .joints()
        .into_iter()
        .map(|j| SceneJoint {
            name: j.name.to_string(),
            center: j.center.into(),
            axis: j.axis.into(),
            distal_bodies: j
                .distal_bodies
                .iter()
                .map(|b| b.name().to_string())
                .collect(),
        })
        .collect();
    let scene = Scene {
        schema: Scene::SCHEMA.to_string(),
        kappa: f.kappa,
        nodes,
        elements,
        obstacles,
        contacts,
        loads: scene_loads,
        joints,
        fingertip: Some(SceneFingertip {
            point: pose.fingertip().into(),
            body: "distal".into(),
        }),
        solution: None,
    };
    scene.validate(&model.source)?;
    Ok(scene)
}

/// Pushes `p` out of every obstacle, a few passes (for points caught between two).
fn push_out(mut p: Point3<f64>, obstacles: &[&Shape]) -> Point3<f64> {
    for _ in 0..6 {
        let mut moved = false;
        for o in obstacles {
            if let Some(pen) = o.penetration(&p) {
                p += pen.normal * (pen.depth + DRAPE_CLEARANCE);
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    p
}

/// The drape from `a` to `b` (ends included): the chord, split recursively at its deepest
/// point inside an obstacle, which is pushed out to the surface, until no piece of it
/// passes through an obstacle. Splitting keeps every piece on the side of the obstacle that
/// its ends are on, where pushing out the points of one long chord could scatter them.
pub(super) fn drape_dense(
    a: Point3<f64>,
    b: Point3<f64>,
    obstacles: &[&Shape],
) -> Vec<Point3<f64>> {
    let mut out = vec![a];
    wrap(a, b, obstacles, 0, &mut out);
    out.push(b);
    out
}

fn wrap(
    a: Point3<f64>,
    b: Point3<f64>,
    obstacles: &[&Shape],
    depth: usize,
    out: &mut Vec<Point3<f64>>,
) {
    const SAMPLES: usize = 16;
    if depth > 14 || (b - a).norm() < 0.05 {
        return;
    }
    let mut deepest: Option<(f64, Point3<f64>)> = None;
    for k in 1..SAMPLES {
        let p = a + (b - a) * (k as f64 / SAMPLES as f64);
        let d: f64 = obstacles
            .iter()
            .filter_map(|o| o.penetration(&p))
            .map(|pen| pen.depth)
            .fold(0.0, f64::max);
        if d > 1e-9 && deepest.is_none_or(|(best, _)| d > best) {
            deepest = Some((d, p));
        }
    }
    let Some((_, p)) = deepest else {
        return;
    };
    let m = push_out(p, obstacles);
    wrap(a, m, obstacles, depth + 1, out);
    out.push(m);
    wrap(m, b, obstacles, depth + 1, out);
}

pub(super) fn polyline_length(pts: &[Point3<f64>]) -> f64 {
    pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// `n - 1` interior points at equal arc length along the drape from `a` to `b`.
fn drape(a: Point3<f64>, b: Point3<f64>, n: usize, obstacles: &[&Shape]) -> Vec<Point3<f64>> {
    let dense = drape_dense(a, b, obstacles);
    let mut cumulative = vec![0.0];
    for w in dense.windows(2) {
        cumulative.push(cumulative.last().unwrap() + (w[1] - w[0]).norm());
    }
    let total = *cumulative.last().unwrap();
    let mut out = Vec::with_capacity(n.saturating_sub(1));
    let mut seg = 0;
    for k in 1..n {
        let s = total * k as f64 / n as f64;
        while seg + 1 < cumulative.len() - 1 && cumulative[seg + 1] < s {
            seg += 1;
        }
        let span = cumulative[seg + 1] - cumulative[seg];
        let t = if span > 0.0 {
            (s - cumulative[seg]) / span
        } else {
            0.0
        };
        let p = dense[seg] + (dense[seg + 1] - dense[seg]) * t;
        out.push(push_out(p, obstacles));
    }
    out
}
