//! Exact derivatives of an equilibrium and its read-outs with respect to its parameters.
//!
//! At an equilibrium x*(p) the energy's gradient vanishes, g(x*(p), p) = 0. Differentiating
//! that identity gives
//!
//! ```text
//! H dx/dp = -dg/dp        (H the exact Hessian at x*, dg/dp the gradient's explicit change)
//! ```
//!
//! one back-substitution per parameter with one factorisation of H. Every read-out is an
//! explicit function of the positions and the parameters, so its derivative follows by the
//! chain rule: element tensions and strains, the force each structure puts on its
//! attachments, the contact forces and through them the joint torques, and the fingertip
//! force f = (J^T)^+ tau, which is linear in the torques (J depends on the posture only).
//!
//! # What a parameter changes
//!
//! A [`Parameter`] acts on a scene through a [`SceneDirection`]: per unit of the parameter,
//! the change of each element's stiffness and rest length, of each load's force, of each
//! obstacle's radius. A string's rest length R is shared among its elements in fixed
//! proportions (the model's [`crate::network::Layout`]), so an element's L = w R and
//! k = E A / L; Young's modulus scales k. A pulley's radius is its obstacle's radius. These
//! are exactly what a parameter file changes (a rest length, E, a pulley radius), so the
//! derivatives are those of the whole pipeline `Params::apply` -> `assemble` -> solve. A bone's
//! shaft or head is also an obstacle ([`Parameter::ObstacleRadius`]); its derivative holds
//! the attachments where they are, unlike a parameter file's bone radius, which moves them
//! with the surface. Bone lengths are not offered: they move the joints themselves.
//!
//! # Kinks
//!
//! The energy is twice differentiable except where an element is exactly at its rest length
//! (tension-only: the stiffness jumps from k to 0) or a node exactly touches an obstacle (the
//! penalty starts). The derivatives use the energy's own rule, taut if l > L and in contact
//! if the depth is > 0, so at a kink they are one-sided: those of the side the equilibrium is
//! on. [`Sensitivities::kinks`] lists every element and contact within [`KINK_BAND`] of a
//! kink, where a finite difference and the derivative may disagree. A parameter that acts on
//! a node nothing holds (a muscle pulling a slack string, whose node then moves a finite
//! distance for any force) has no derivative: that is an error naming the node.

use std::collections::BTreeMap;
use std::fmt;

use nalgebra::{Point3, Vector3};

use crate::energy::{ContactCurvature, Contacts, System};
use crate::equilibrium::Equilibrium;
use crate::error::ModelError;
use crate::geometry::{CompiledShape, Penetration};
use crate::network::Model;
use crate::scene::Scene;
use crate::solver::SparseHessian;

/// How close to a kink an element's stretch (relative to its rest length) or a contact's
/// depth (mm) must be for it to be reported.
pub const KINK_BAND: f64 = 1e-9;

/// A parameter of a model with respect to which derivatives are taken.
///
/// Written (and parsed) as `E.structure.NAME`, `E.string.NAME` (Young's modulus, MPa),
/// `L.structure.NAME`, `L.string.NAME` (rest length, mm), `F.MUSCLE` (muscle force, N),
/// `r.pulley.NAME` (pulley radius, mm) and `r.obstacle.NAME` (an obstacle's radius, mm).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parameter {
    /// Young's modulus of every string of a structure (MPa).
    StructureModulus(String),
    /// Young's modulus of one string (MPa).
    StringModulus(String),
    /// The rest length of every string of a structure, shifted together (mm); its value is
    /// their mean rest length.
    StructureRestLength(String),
    /// The rest length of one string (mm).
    StringRestLength(String),
    /// A muscle's force (N).
    MuscleForce(String),
    /// A pulley's radius (mm), by the pulley's name (`b`).
    PulleyRadius(String),
    /// The radius of one obstacle of the scene (mm), by its name (`pip_head`,
    /// `proximal_shaft`); attachments stay where they are.
    ObstacleRadius(String),
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Parameter::StructureModulus(n) => write!(f, "E.structure.{n}"),
            Parameter::StringModulus(n) => write!(f, "E.string.{n}"),
            Parameter::StructureRestLength(n) => write!(f, "L.structure.{n}"),
            Parameter::StringRestLength(n) => write!(f, "L.string.{n}"),
            Parameter::MuscleForce(n) => write!(f, "F.{n}"),
            Parameter::PulleyRadius(n) => write!(f, "r.pulley.{n}"),
            Parameter::ObstacleRadius(n) => write!(f, "r.obstacle.{n}"),
        }
    }
}

impl std::str::FromStr for Parameter {
    type Err = String;

    fn from_str(s: &str) -> Result<Parameter, String> {
        let parts: Vec<&str> = s.splitn(3, '.').collect();
        let name = |k: usize| {
            parts
                .get(k)
                .filter(|n| !n.is_empty())
                .map(|n| n.to_string())
                .ok_or_else(|| format!("parameter {s:?}: no name after {:?}", parts[..k].join(".")))
        };
        match (parts[0], parts.get(1).copied()) {
            ("E", Some("structure")) => Ok(Parameter::StructureModulus(name(2)?)),
            ("E", Some("string")) => Ok(Parameter::StringModulus(name(2)?)),
            ("L", Some("structure")) => Ok(Parameter::StructureRestLength(name(2)?)),
            ("L", Some("string")) => Ok(Parameter::StringRestLength(name(2)?)),
            ("r", Some("pulley")) => Ok(Parameter::PulleyRadius(name(2)?)),
            ("r", Some("obstacle")) => Ok(Parameter::ObstacleRadius(name(2)?)),
            ("F", Some(_)) => Ok(Parameter::MuscleForce(s[2..].to_string())),
            _ => Err(format!(
                "parameter {s:?}: expected E.structure.NAME, E.string.NAME, L.structure.NAME, \
                 L.string.NAME, F.MUSCLE, r.pulley.NAME or r.obstacle.NAME"
            )),
        }
    }
}

/// What a unit change of a parameter does to a scene's numbers (sparse lists by index).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneDirection {
    /// Change of stiffness per element index (N/mm per unit of the parameter).
    pub stiffness: Vec<(usize, f64)>,
    /// Change of rest length per element index (mm per unit).
    pub rest_length: Vec<(usize, f64)>,
    /// Change of force per load index (N per unit).
    pub force: Vec<(usize, f64)>,
    /// Change of radius per obstacle index (mm per unit).
    pub radius: Vec<(usize, f64)>,
}

impl Parameter {
    /// The strings of the model this parameter acts on (indices into the model file).
    fn strings(&self, model: &Model) -> Vec<usize> {
        let f = &model.file;
        let matching = |pred: &dyn Fn(&crate::network::ModelString) -> bool| -> Vec<usize> {
            (0..f.strings.len())
                .filter(|&i| pred(&f.strings[i]))
                .collect()
        };
        match self {
            Parameter::StructureModulus(n) | Parameter::StructureRestLength(n) => {
                matching(&|s| &s.structure == n)
            }
            Parameter::StringModulus(n) | Parameter::StringRestLength(n) => {
                matching(&|s| &s.name == n)
            }
            _ => Vec::new(),
        }
    }

    fn unknown(&self, model: &Model, what: &str) -> ModelError {
        ModelError::invalid(
            &model.source,
            format!("parameter {self}"),
            format!("no {what} of that name"),
        )
    }

    /// The parameter's value in `model` and `scene` (MPa, mm or N): for a structure, the
    /// mean over its strings.
    pub fn value(&self, model: &Model, scene: &Scene) -> Result<f64, ModelError> {
        let mean = |v: Vec<f64>, what: &str| {
            if v.is_empty() {
                Err(self.unknown(model, what))
            } else {
                Ok(v.iter().sum::<f64>() / v.len() as f64)
            }
        };
        let strings = self.strings(model);
        match self {
            Parameter::StructureModulus(_) | Parameter::StringModulus(_) => mean(
                strings
                    .iter()
                    .map(|&i| model.file.strings[i].youngs_modulus)
                    .collect(),
                "structure or string",
            ),
            Parameter::StructureRestLength(_) | Parameter::StringRestLength(_) => mean(
                strings
                    .iter()
                    .map(|&i| model.layout.strings[i].rest_length)
                    .collect(),
                "structure or string",
            ),
            Parameter::MuscleForce(m) => mean(
                scene
                    .loads
                    .iter()
                    .filter(|l| &l.muscle == m)
                    .map(|l| l.force)
                    .collect(),
                "muscle",
            ),
            Parameter::PulleyRadius(_) | Parameter::ObstacleRadius(_) => mean(
                self.obstacles(scene)
                    .iter()
                    .map(|&o| scene.obstacles[o].shape.radius())
                    .collect(),
                "obstacle",
            ),
        }
    }

    fn obstacles(&self, scene: &Scene) -> Vec<usize> {
        let name = match self {
            Parameter::PulleyRadius(n) => format!("pulley_{n}"),
            Parameter::ObstacleRadius(n) => n.clone(),
            _ => return Vec::new(),
        };
        (0..scene.obstacles.len())
            .filter(|&o| scene.obstacles[o].name == name)
            .collect()
    }

    /// What a unit change of this parameter does to `scene`, which was assembled from
    /// `model`.
    pub fn direction(&self, model: &Model, scene: &Scene) -> Result<SceneDirection, ModelError> {
        let mut d = SceneDirection::default();
        match self {
            Parameter::StructureModulus(_)
            | Parameter::StringModulus(_)
            | Parameter::StructureRestLength(_)
            | Parameter::StringRestLength(_) => {
                let strings = self.strings(model);
                if strings.is_empty() {
                    return Err(self.unknown(model, "structure or string"));
                }
                let modulus = matches!(
                    self,
                    Parameter::StructureModulus(_) | Parameter::StringModulus(_)
                );
                for &si in &strings {
                    let s = &model.file.strings[si];
                    let rest = model.layout.strings[si].rest_length;
                    for (i, e) in scene.elements.iter().enumerate() {
                        if e.string.as_deref() != Some(s.name.as_str()) {
                            continue;
                        }
                        if modulus {
                            // k = E A / L.
                            d.stiffness.push((i, e.stiffness / s.youngs_modulus));
                        } else {
                            // L = w R and k = E A / (w R).
                            d.rest_length.push((i, e.rest_length / rest));
                            d.stiffness.push((i, -e.stiffness / rest));
                        }
                    }
                }
            }
            Parameter::MuscleForce(m) => {
                d.force = (0..scene.loads.len())
                    .filter(|&l| &scene.loads[l].muscle == m)
                    .map(|l| (l, 1.0))
                    .collect();
                if d.force.is_empty() {
                    return Err(self.unknown(model, "muscle"));
                }
            }
            Parameter::PulleyRadius(_) | Parameter::ObstacleRadius(_) => {
                d.radius = self
                    .obstacles(scene)
                    .into_iter()
                    .map(|o| (o, 1.0))
                    .collect();
                if d.radius.is_empty() {
                    return Err(self.unknown(model, "obstacle"));
                }
            }
        }
        Ok(d)
    }
}

/// The derivative of an equilibrium and its read-outs along one [`SceneDirection`].
#[derive(Debug, Clone, PartialEq)]
pub struct Derivative {
    /// Of every node's position (mm per unit of the parameter; zero for fixed nodes).
    pub positions: Vec<Vector3<f64>>,
    /// Of every element's tension (N per unit).
    pub tensions: Vec<f64>,
    /// Of every element's strain (per unit).
    pub strains: Vec<f64>,
    /// Of every element's rest length (mm per unit): the parameter's own effect.
    pub rest_lengths: Vec<f64>,
    /// Of the force on the node of each touching contact pair (N per unit), as
    /// [`crate::readout::Readout::contact_forces`]: (index of the pair, derivative); pairs
    /// not touching have none.
    pub contact_forces: Vec<(usize, Vector3<f64>)>,
    /// Of the force each structure puts on its attachments (N per unit), by structure.
    pub structure_attachment_forces: BTreeMap<String, Vector3<f64>>,
    /// Of each joint torque (N·mm per unit), by joint.
    pub joint_torques: BTreeMap<String, f64>,
    /// Of the fingertip force (N per unit) and of its sagittal projection.
    pub fingertip_force: Option<(Vector3<f64>, [f64; 2])>,
}

/// An element or contact at a kink of the energy (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum Kink {
    /// An element whose stretch is within [`KINK_BAND`] of zero, relative to its rest length.
    Element {
        /// Element index.
        index: usize,
        /// Its stretch l - L (mm).
        stretch: f64,
    },
    /// A contact pair whose depth is within [`KINK_BAND`] mm of zero.
    Contact {
        /// Index into the scene's contacts.
        index: usize,
        /// Its signed depth (mm, positive inside).
        depth: f64,
    },
}

/// Derivatives of one equilibrium along several directions.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivities {
    /// One per direction, in order.
    pub derivatives: Vec<Derivative>,
    /// Elements and contacts at a kink, where the derivatives are one-sided.
    pub kinks: Vec<Kink>,
}

/// Derivatives of the equilibrium `eq` of `scene` along each of `directions`, using
/// `hessian` (which must have been built for `scene`'s topology) for the factorisation.
/// `regularization` is the relative diagonal shift of [`crate::SolverOptions`], which fixes
/// the nodes nothing holds (they do not move) without changing the others measurably.
pub fn sensitivities(
    scene: &Scene,
    eq: &Equilibrium,
    directions: &[SceneDirection],
    hessian: &mut SparseHessian,
    regularization: f64,
) -> Result<Sensitivities, ModelError> {
    let dx = position_derivatives(
        scene,
        &eq.positions,
        directions,
        hessian,
        regularization,
        true,
    )?;
    Ok(sensitivities_from_derivatives(scene, eq, directions, &dx))
}

/// The read-outs' derivatives and the kinks of [`sensitivities`], from the positions'
/// derivatives `dx` (strict ones, one per direction).
pub(crate) fn sensitivities_from_derivatives(
    scene: &Scene,
    eq: &Equilibrium,
    directions: &[SceneDirection],
    dx: &[Vec<Vector3<f64>>],
) -> Sensitivities {
    let touching = touching_contacts(scene, &eq.positions);
    let derivatives = dx
        .iter()
        .zip(directions)
        .map(|(dx, dir)| readout_derivative(scene, &eq.positions, &touching, dx, dir))
        .collect();
    Sensitivities {
        derivatives,
        kinks: kinks(scene, &eq.positions),
    }
}

/// The derivatives of every node's position (mm per unit, zero for fixed nodes) at the
/// equilibrium `positions` of `scene` along each of `directions` (see [`sensitivities`]).
/// With `strict`, a direction acting on a node nothing holds is an error; without, that
/// node is left where it is and the iterative refinement against the regularisation's bias
/// is skipped (for predicting a warm start, where a rough guess will do: the refinement's
/// two extra solves and products per direction took half the prediction's time).
pub fn position_derivatives(
    scene: &Scene,
    positions: &[Point3<f64>],
    directions: &[SceneDirection],
    hessian: &mut SparseHessian,
    regularization: f64,
    strict: bool,
) -> Result<Vec<Vec<Vector3<f64>>>, ModelError> {
    let system = System::new(scene);
    assemble_exact(&system, positions, hessian);
    let request = DerivativeRequest {
        scene,
        positions,
        directions,
        regularization,
        strict,
    };
    derivatives_from_assembled(&request, &system, hessian)
}

/// What [`position_derivatives`] is asked: the equilibrium `positions` (every node's, mm) of
/// `scene`, the `directions`, the relative `regularization` and whether to be `strict`.
pub(crate) struct DerivativeRequest<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its equilibrium: every node's position (mm).
    pub positions: &'a [Point3<f64>],
    /// The parameter directions.
    pub directions: &'a [SceneDirection],
    /// Relative diagonal shift (see [`crate::SolverOptions::regularization`]).
    pub regularization: f64,
    /// Whether a direction acting on a node nothing holds is an error.
    pub strict: bool,
}

/// Assembles into `hessian` the exact Hessian of `system` (every contact pair, slack
/// elements contributing nothing) at `positions` (every node's, mm).
pub(crate) fn assemble_exact(
    system: &System,
    positions: &[Point3<f64>],
    hessian: &mut SparseHessian,
) {
    let x: Vec<Point3<f64>> = system.node_of_free.iter().map(|&i| positions[i]).collect();
    hessian.assemble(system, &x, ContactCurvature::Exact, 0.0, Contacts::All);
}

/// [`position_derivatives`] of `request` with `hessian` holding the exact Hessian at its
/// positions ([`assemble_exact`]), not yet shifted or factorised; `system` is its scene
/// compiled.
pub(crate) fn derivatives_from_assembled(
    request: &DerivativeRequest,
    system: &System,
    hessian: &mut SparseHessian,
) -> Result<Vec<Vec<Vector3<f64>>>, ModelError> {
    let &DerivativeRequest {
        scene,
        positions,
        directions,
        regularization,
        strict,
    } = request;
    let scale = hessian.max_diagonal().max(1e-12);
    let shift = regularization.max(1e-12) * scale;
    hessian.add_to_diagonal(shift);
    if !hessian.factorize() {
        return Err(ModelError::invalid(
            "<scene>",
            "equilibrium",
            "its Hessian is not positive definite (a saddle, not a stable equilibrium): \
             the derivatives are not defined",
        ));
    }
    let held = held_nodes(scene, system, positions);
    let mut out = Vec::with_capacity(directions.len());
    for (k, dir) in directions.iter().enumerate() {
        let mut rhs = explicit_gradient_change(scene, system, positions, dir);
        for (f, r) in rhs.iter_mut().enumerate() {
            if !held[f] && r.norm() > 0.0 {
                if strict {
                    return Err(ModelError::invalid(
                        "<scene>",
                        format!("direction {k}"),
                        format!(
                            "acts on node {:?}, which nothing holds (a slack string): the \
                             equilibrium has no derivative there",
                            scene.nodes[system.node_of_free[f]].name
                        ),
                    ));
                }
                *r = Vector3::zeros();
            }
        }
        for r in &mut rhs {
            *r = -*r;
        }
        if strict {
            solve_refined(hessian, shift, &mut rhs);
        } else {
            hessian.solve(&mut rhs);
        }
        let mut dx = vec![Vector3::zeros(); scene.nodes.len()];
        for (f, &i) in system.node_of_free.iter().enumerate() {
            dx[i] = rhs[f];
        }
        out.push(dx);
    }
    Ok(out)
}

/// Solves H x = b in place with the factorisation of H + shift I: the solve, then two steps
/// of iterative refinement against H itself, which remove the shift's bias (relative
/// shift / eigenvalue, 1e-8 along a chain of ten stiff elements) from every direction
/// that H determines; nodes nothing holds (zero rows of H) stay at zero.
fn solve_refined(hessian: &mut SparseHessian, shift: f64, b: &mut [Vector3<f64>]) {
    let rhs = b.to_vec();
    hessian.solve(b);
    let mut hx = vec![Vector3::zeros(); b.len()];
    let mut r = vec![Vector3::zeros(); b.len()];
    for _ in 0..2 {
        hessian.multiply(b, &mut hx);
        for i in 0..b.len() {
            // (H + shift I) x - shift x = H x.
            r[i] = rhs[i] - (hx[i] - b[i] * shift);
        }
        hessian.solve(&mut r);
        for i in 0..b.len() {
            b[i] += r[i];
        }
    }
}

/// Whether each free node is held by something (a taut element, a contact or a loaded
/// muscle pulling it against one); a node with none has a zero block in the Hessian.
fn held_nodes(scene: &Scene, system: &System, positions: &[Point3<f64>]) -> Vec<bool> {
    let mut held = vec![false; system.n_free()];
    for e in &scene.elements {
        let l = (positions[e.b] - positions[e.a]).norm();
        if l > e.rest_length {
            for n in [e.a, e.b] {
                if let Some(f) = system.free_of_node[n] {
                    held[f] = true;
                }
            }
        }
    }
    for &[n, o] in &scene.contacts {
        if let Some(f) = system.free_of_node[n]
            && scene.obstacles[o]
                .shape
                .penetration(&positions[n])
                .is_some()
        {
            held[f] = true;
        }
    }
    held
}

/// The explicit change of the energy's gradient, dg/dp at fixed positions, per free node.
fn explicit_gradient_change(
    scene: &Scene,
    system: &System,
    positions: &[Point3<f64>],
    dir: &SceneDirection,
) -> Vec<Vector3<f64>> {
    let mut out = vec![Vector3::zeros(); system.n_free()];
    let mut add = |node: usize, v: Vector3<f64>| {
        if let Some(f) = system.free_of_node[node] {
            out[f] += v;
        }
    };
    // Element e pulls its end a with k (l - L) u, u = (x_a - x_b) / l, in the gradient.
    let mut per_element: BTreeMap<usize, (f64, f64)> = BTreeMap::new();
    for &(e, dk) in &dir.stiffness {
        per_element.entry(e).or_default().0 += dk;
    }
    for &(e, dl) in &dir.rest_length {
        per_element.entry(e).or_default().1 += dl;
    }
    for (&i, &(dk, dl)) in &per_element {
        let e = &scene.elements[i];
        let d = positions[e.a] - positions[e.b];
        let l = d.norm();
        let stretch = l - e.rest_length;
        if stretch > 0.0 {
            let u = d / l;
            let v = u * (dk * stretch - e.stiffness * dl);
            add(e.a, v);
            add(e.b, -v);
        }
    }
    for &(li, df) in &dir.force {
        let load = &scene.loads[li];
        let v = positions[load.node] - Point3::from(load.origin);
        let n = v.norm();
        if n > 0.0 {
            add(load.node, v * (df / n));
        }
    }
    for &(o, dr) in &dir.radius {
        let shape = CompiledShape::from(&scene.obstacles[o].shape);
        for &[n, _] in scene.contacts.iter().filter(|c| c[1] == o) {
            // The contact's gradient is -kappa (r - d) n, so d/dr is -kappa n.
            if let Some(p) = shape.penetration(&positions[n]) {
                add(n, -p.normal * (scene.kappa * dr));
            }
        }
    }
    out
}

/// The read-outs' derivatives (see [`crate::readout::Readout`] for the read-outs) from the
/// positions' derivative `dx` (every node) and the parameters' own change `dir`.
/// The contact pairs touching at `positions` (on free nodes): (pair index, node, obstacle,
/// penetration), computed once for all directions.
fn touching_contacts(
    scene: &Scene,
    positions: &[Point3<f64>],
) -> Vec<(usize, usize, usize, Penetration)> {
    let shapes: Vec<CompiledShape> = scene
        .obstacles
        .iter()
        .map(|o| CompiledShape::from(&o.shape))
        .collect();
    scene
        .contacts
        .iter()
        .enumerate()
        .filter(|(_, [n, _])| !scene.nodes[*n].fixed)
        .filter_map(|(ci, &[n, o])| shapes[o].penetration(&positions[n]).map(|p| (ci, n, o, p)))
        .collect()
}

fn readout_derivative(
    scene: &Scene,
    positions: &[Point3<f64>],
    touching: &[(usize, usize, usize, Penetration)],
    dx: &[Vector3<f64>],
    dir: &SceneDirection,
) -> Derivative {
    let n_el = scene.elements.len();
    let mut dk = vec![0.0; n_el];
    let mut dl = vec![0.0; n_el];
    for &(e, v) in &dir.stiffness {
        dk[e] += v;
    }
    for &(e, v) in &dir.rest_length {
        dl[e] += v;
    }
    let mut dr = vec![0.0; scene.obstacles.len()];
    for &(o, v) in &dir.radius {
        dr[o] += v;
    }
    let mut tensions = vec![0.0; n_el];
    let mut strains = vec![0.0; n_el];
    let mut attachment: BTreeMap<usize, Vector3<f64>> = BTreeMap::new();
    let mut structure_attachment_forces: BTreeMap<String, Vector3<f64>> = BTreeMap::new();
    for (i, e) in scene.elements.iter().enumerate() {
        let d = positions[e.b] - positions[e.a];
        let l = d.norm();
        let stretch = l - e.rest_length;
        if stretch <= 0.0 {
            continue;
        }
        let u = d / l;
        let dd = dx[e.b] - dx[e.a];
        let dstretch = u.dot(&dd) - dl[i];
        let t = e.stiffness * stretch;
        let dt = dk[i] * stretch + e.stiffness * dstretch;
        tensions[i] = dt;
        strains[i] = dstretch / e.rest_length - stretch * dl[i] / (e.rest_length * e.rest_length);
        // The element pulls a fixed end a with u t and a fixed end b with -u t.
        let du = (dd - u * u.dot(&dd)) / l;
        let df = du * t + u * dt;
        for (node, sign) in [(e.a, 1.0), (e.b, -1.0)] {
            if scene.nodes[node].fixed {
                *attachment.entry(node).or_default() += df * sign;
                *structure_attachment_forces
                    .entry(e.structure.clone())
                    .or_default() += df * sign;
            }
        }
    }
    // Forces on each body and their points' motion: (point, its motion, force, its change).
    type Contribution = (Point3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>);
    let mut on_body: BTreeMap<String, Vec<Contribution>> = BTreeMap::new();
    let mut contact_forces = Vec::with_capacity(touching.len());
    for (&i, f) in &attachment {
        let body = scene.nodes[i]
            .body
            .clone()
            .unwrap_or_else(|| "ground".into());
        on_body.entry(body).or_default().push((
            positions[i],
            Vector3::zeros(),
            Vector3::zeros(),
            *f,
        ));
    }
    for &(ci, n, o, p) in touching {
        let obstacle = &scene.obstacles[o];
        // The force on the node is f = kappa depth normal = -grad E_c, so
        // df = -H_c dx + kappa normal dr; the bone takes -f.
        let f = p.normal * (scene.kappa * p.depth);
        let df = -(p.hessian(scene.kappa, true) * dx[n]) + p.normal * (scene.kappa * dr[o]);
        contact_forces.push((ci, df));
        on_body
            .entry(obstacle.body.clone())
            .or_default()
            .push((positions[n], dx[n], -f, -df));
    }
    let mut joint_torques = BTreeMap::new();
    for j in &scene.joints {
        let axis = Vector3::from(j.axis).normalize();
        let c = Point3::from(j.center);
        let m: f64 = j
            .distal_bodies
            .iter()
            .filter_map(|b| on_body.get(b))
            .flatten()
            .map(|(p, dp, f, df)| (dp.cross(f) + (p - c).cross(df)).dot(&axis))
            .sum();
        joint_torques.insert(j.name.clone(), m);
    }
    let fingertip_force =
        crate::wrench::fingertip_force(scene, &joint_torques).map(|f| (f.force, f.sagittal));
    Derivative {
        positions: dx.to_vec(),
        tensions,
        strains,
        rest_lengths: dl,
        contact_forces,
        structure_attachment_forces,
        joint_torques,
        fingertip_force,
    }
}

fn kinks(scene: &Scene, positions: &[Point3<f64>]) -> Vec<Kink> {
    let mut out = Vec::new();
    for (index, e) in scene.elements.iter().enumerate() {
        let stretch = (positions[e.b] - positions[e.a]).norm() - e.rest_length;
        if stretch.abs() <= KINK_BAND * e.rest_length
            && !(scene.nodes[e.a].fixed && scene.nodes[e.b].fixed)
        {
            out.push(Kink::Element { index, stretch });
        }
    }
    for (index, &[n, o]) in scene.contacts.iter().enumerate() {
        if scene.nodes[n].fixed {
            continue;
        }
        let shape = CompiledShape::from(&scene.obstacles[o].shape);
        if let Some((depth, _)) = shape.signed_depth(&positions[n], KINK_BAND)
            && depth.abs() <= KINK_BAND
        {
            out.push(Kink::Contact { index, depth });
        }
    }
    out
}

/// The strain of a structure: the total stretch of its elements over their total rest
/// length, sum max(0, l - L) / sum L (the strain a gauge spanning the whole structure reads).
/// `None` if the scene has no element of that structure.
pub fn structure_strain(scene: &Scene, strains: &[f64], structure: &str) -> Option<f64> {
    let (mut stretch, mut rest) = (0.0, 0.0);
    for (e, s) in scene.elements.iter().zip(strains) {
        if e.structure == structure {
            stretch += s * e.rest_length;
            rest += e.rest_length;
        }
    }
    (rest > 0.0).then(|| stretch / rest)
}

impl Derivative {
    /// The derivative of [`structure_strain`] (per unit of the parameter), given the
    /// equilibrium's element strains.
    pub fn structure_strain(&self, scene: &Scene, strains: &[f64], structure: &str) -> Option<f64> {
        let (mut stretch, mut rest, mut d_stretch, mut d_rest) = (0.0, 0.0, 0.0, 0.0);
        for (i, (e, s)) in scene.elements.iter().zip(strains).enumerate() {
            if e.structure == structure {
                stretch += s * e.rest_length;
                rest += e.rest_length;
                d_stretch += self.strains[i] * e.rest_length + s * self.rest_lengths[i];
                d_rest += self.rest_lengths[i];
            }
        }
        (rest > 0.0).then(|| (d_stretch - stretch / rest * d_rest) / rest)
    }
}
