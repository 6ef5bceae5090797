//! `extensor.Solution`: a converged equilibrium of a scene, its read-outs as numpy arrays,
//! DataFrames and dicts.

use std::collections::BTreeMap;
use std::sync::Arc;

use extensor_model::{Equilibrium, Scene as RustScene};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::frame::Frame;

/// The equilibrium of a scene (`Scene.solve()`): positions (mm), forces (N), torques (N·mm),
/// and the solver's figures.
#[pyclass(frozen, module = "extensor")]
pub struct Solution {
    pub(crate) scene: Arc<RustScene>,
    pub(crate) eq: Equilibrium,
    /// Keys written beside the scene's own (its lesions).
    pub(crate) extra: Option<Arc<serde_json::Value>>,
}

/// A vector's three components and its magnitude.
fn components(v: &nalgebra::Vector3<f64>) -> [f64; 4] {
    [v.x, v.y, v.z, v.norm()]
}

/// Adds the columns fx_n, fy_n, fz_n and force_n (magnitude) of `forces` to `frame`.
fn force_columns<'py>(frame: Frame<'py>, forces: &[[f64; 4]]) -> PyResult<Frame<'py>> {
    let col = |k: usize| forces.iter().map(|f| f[k]).collect::<Vec<f64>>();
    frame
        .f64("fx_n", col(0))?
        .f64("fy_n", col(1))?
        .f64("fz_n", col(2))?
        .f64("force_n", col(3))
}

#[pymethods]
impl Solution {
    /// Every node's equilibrium position (mm, global frame), N x 3 in node order (fixed
    /// nodes where the scene puts them; the nodes of `undetermined_nodes` where the solve
    /// left them).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .eq
            .positions
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect();
        PyArray1::from_vec(py, flat).reshape([self.eq.positions.len(), 3])
    }

    /// The force the fingertip exerts on the world when it balances the joint torques (N,
    /// global frame, shape (3,)); None when the scene has no joints or fingertip.
    #[getter]
    fn fingertip_force<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.eq
            .readout
            .fingertip
            .as_ref()
            .map(|f| PyArray1::from_vec(py, vec![f.force.x, f.force.y, f.force.z]))
    }

    /// The torque of the network about each joint's axis (N·mm, positive flexes; for
    /// `mcp_abduction` positive deviates radially), by joint name.
    #[getter]
    fn joint_torques(&self) -> BTreeMap<String, f64> {
        self.eq.readout.joint_torques.clone()
    }

    /// Minimiser iterations (both stages of a cold solve).
    #[getter]
    fn iterations(&self) -> usize {
        self.eq.minimum.iterations
    }

    /// The largest free-node residual force at the solution (N).
    #[getter]
    fn max_residual_n(&self) -> f64 {
        self.eq.minimum.max_residual
    }

    /// The largest residual force at the start of each iteration (N).
    #[getter]
    fn residual_history<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.eq.minimum.residual_history.clone())
    }

    /// Whether the residual met the tolerance (always True: a solve that does not raises
    /// NotConverged).
    #[getter]
    fn converged(&self) -> bool {
        self.eq.minimum.converged()
    }

    /// The minimiser: `newton` or `lbfgs`.
    #[getter]
    fn method(&self) -> &'static str {
        self.eq.minimum.method.name()
    }

    /// Whether the equilibrium is a stable minimum (False: a saddle, a string balanced on a
    /// bone); None where it was not checked (L-BFGS).
    #[getter]
    fn stable(&self) -> Option<bool> {
        self.eq.minimum.stable
    }

    /// The free nodes whose place the equilibrium does not determine (slack chains), by name.
    #[getter]
    fn undetermined_nodes(&self) -> Vec<String> {
        self.eq
            .readout
            .undetermined
            .iter()
            .map(|&i| self.scene.nodes[i].name.clone())
            .collect()
    }

    /// One row per element: element (index), structure, string, fiber (nullable), node_a,
    /// node_b (node names), rest_length_mm, stiffness_n_per_mm, length_mm, tension_n, strain
    /// (max(0, l - L)/L).
    #[getter]
    fn elements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.scene;
        let e = &s.elements;
        let p = &self.eq.positions;
        let name = |i: usize| s.nodes[i].name.clone();
        Frame::new(py)
            .u64("element", (0..e.len() as u64).collect())?
            .str("structure", e.iter().map(|x| x.structure.clone()).collect())?
            .str(
                "string",
                e.iter()
                    .map(|x| x.string.clone().unwrap_or_default())
                    .collect(),
            )?
            .opt_i64("fiber", e.iter().map(|x| x.fiber.map(i64::from)).collect())?
            .str("node_a", e.iter().map(|x| name(x.a)).collect())?
            .str("node_b", e.iter().map(|x| name(x.b)).collect())?
            .f64("rest_length_mm", e.iter().map(|x| x.rest_length).collect())?
            .f64(
                "stiffness_n_per_mm",
                e.iter().map(|x| x.stiffness).collect(),
            )?
            .f64(
                "length_mm",
                e.iter().map(|x| (p[x.b] - p[x.a]).norm()).collect(),
            )?
            .f64("tension_n", self.eq.readout.tensions.clone())?
            .f64("strain", self.eq.readout.strains.clone())?
            .build()
    }

    /// One row per fixed node: node, body, and the force the network puts on it and so on
    /// its bone (fx_n, fy_n, fz_n, global frame; force_n its magnitude).
    #[getter]
    fn attachments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = &self.eq.readout.attachment_forces;
        let nodes = &self.scene.nodes;
        let forces: Vec<[f64; 4]> = a.values().map(components).collect();
        let frame = Frame::new(py)
            .str("node", a.keys().map(|&i| nodes[i].name.clone()).collect())?
            .str(
                "body",
                a.keys()
                    .map(|&i| nodes[i].body.clone().unwrap_or_else(|| "ground".into()))
                    .collect(),
            )?;
        force_columns(frame, &forces)?.build()
    }

    /// One row per structure that pulls on an attachment: structure, and the force it puts
    /// on the bones there (fx_n, fy_n, fz_n, global; force_n its magnitude): the medial
    /// tendon's on the middle phalanx, the terminal tendon's on the distal phalanx.
    #[getter]
    fn structure_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.eq.readout.structure_attachment_forces;
        let forces: Vec<[f64; 4]> = s.values().map(components).collect();
        let frame = Frame::new(py).str("structure", s.keys().cloned().collect())?;
        force_columns(frame, &forces)?.build()
    }

    /// One row per contact pair: node, obstacle, body (the obstacle's bone), and the force of
    /// the bone on the node (fx_n, fy_n, fz_n, global; kappa times the penetration along the
    /// outward normal; force_n its magnitude; zero where the node does not touch).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.scene;
        let forces: Vec<[f64; 4]> = self
            .eq
            .readout
            .contact_forces
            .iter()
            .map(components)
            .collect();
        let frame = Frame::new(py)
            .str(
                "node",
                s.contacts
                    .iter()
                    .map(|c| s.nodes[c[0]].name.clone())
                    .collect(),
            )?
            .str(
                "obstacle",
                s.contacts
                    .iter()
                    .map(|c| s.obstacles[c[1]].name.clone())
                    .collect(),
            )?
            .str(
                "body",
                s.contacts
                    .iter()
                    .map(|c| s.obstacles[c[1]].body.clone())
                    .collect(),
            )?;
        force_columns(frame, &forces)?.build()
    }

    /// The solved scene as extensor-scene/1 JSON, its `solution` block filled: the bytes
    /// `cargo xtask solve` writes for the same scene.
    fn to_json(&self) -> String {
        let mut scene = (*self.scene).clone();
        scene.solution = Some(self.eq.to_scene_solution(&self.scene));
        scene.to_json(self.extra.as_deref())
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution({} iterations, max residual {:.2e} N, joint torques {:?} N·mm)",
            self.eq.minimum.iterations, self.eq.minimum.max_residual, self.eq.readout.joint_torques
        )
    }
}
