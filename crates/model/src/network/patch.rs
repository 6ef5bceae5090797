//! Changing the numbers of an assembled scene without assembling it again.
//!
//! Batch work (the identification's swarm) solves the same model at the same postures
//! thousands of times with other materials, rest lengths and pulley radii. None of those
//! move a node or a bone, so an assembled scene can take them in place: the elements'
//! stiffness and rest length, the pulleys' radii, kappa and the muscle forces. The numbers are
//! computed by the same code as in [`super::assemble`], so a patched scene equals a freshly
//! assembled one in every element, obstacle and load (its starting positions aside, which
//! only matter to a cold solve).

use super::{Loads, Model};
use crate::error::ModelError;
use crate::geometry::Shape;
use crate::scene::Scene;

/// The map from a model's strings and pulleys to the elements and obstacles of a scene
/// assembled from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePatch {
    /// For each scene element: (index of its string in the model file, index of its span).
    element_span: Vec<(usize, usize)>,
    /// For each pulley of the skeleton: the index of its obstacle in the scene.
    pulley_obstacle: Vec<usize>,
    /// The skeleton the scene was assembled on, radii of pulleys aside (a patch cannot move
    /// bones).
    skeleton: crate::skeleton::SkeletonSpec,
}

impl ScenePatch {
    /// The map for `scene`, which must have been assembled from `model` (or from the same
    /// model with other parameters).
    pub fn new(model: &Model, scene: &Scene) -> Result<ScenePatch, ModelError> {
        let mismatch = |what: String| {
            ModelError::invalid(
                &model.source,
                "scene",
                format!("was not assembled from this model: {what}"),
            )
        };
        let mut element_span = Vec::with_capacity(scene.elements.len());
        for (si, (s, layout)) in model
            .file
            .strings
            .iter()
            .zip(&model.layout.strings)
            .enumerate()
        {
            for (span, sl) in layout.spans.iter().enumerate() {
                for _ in 0..sl.elements {
                    let k = element_span.len();
                    match scene.elements.get(k) {
                        Some(e) if e.string.as_deref() == Some(s.name.as_str()) => {
                            element_span.push((si, span))
                        }
                        _ => {
                            return Err(mismatch(format!(
                                "element {k} is not of string {:?}",
                                s.name
                            )));
                        }
                    }
                }
            }
        }
        if element_span.len() != scene.elements.len() {
            return Err(mismatch(format!(
                "{} elements, the model has {}",
                scene.elements.len(),
                element_span.len()
            )));
        }
        let pulley_obstacle = model
            .skeleton
            .pulleys
            .iter()
            .map(|p| {
                let name = format!("pulley_{}", p.name);
                scene
                    .obstacles
                    .iter()
                    .position(|o| o.name == name)
                    .ok_or_else(|| mismatch(format!("no obstacle {name}")))
            })
            .collect::<Result<_, _>>()?;
        Ok(ScenePatch {
            element_span,
            pulley_obstacle,
            skeleton: without_pulley_radii(&model.skeleton),
        })
    }

    /// Sets every element's rest length and stiffness, every pulley's radius and kappa in
    /// `scene` to those of `model`. Errors if `model`'s bones or pulley positions differ from
    /// those the scene was assembled with (that needs a new assembly).
    pub fn apply(&self, model: &Model, scene: &mut Scene) -> Result<(), ModelError> {
        if without_pulley_radii(&model.skeleton) != self.skeleton {
            return Err(ModelError::invalid(
                &model.source,
                "bones",
                "differ from those the scene was assembled on: assemble it again",
            ));
        }
        for (e, &(si, span)) in scene.elements.iter_mut().zip(&self.element_span) {
            let s = &model.file.strings[si];
            let (rest, stiffness) =
                model.layout.strings[si].element(span, s.youngs_modulus, s.area);
            e.rest_length = rest;
            e.stiffness = stiffness;
        }
        for (p, &o) in model.skeleton.pulleys.iter().zip(&self.pulley_obstacle) {
            match &mut scene.obstacles[o].shape {
                Shape::Sphere { radius, .. } | Shape::Cylinder { radius, .. } => *radius = p.radius,
            }
        }
        scene.kappa = model.file.kappa;
        Ok(())
    }
}

/// Sets the force of every load of `scene` from `loads` (muscles not named pull with 0 N).
/// Errors on a muscle the scene does not have, or a force that is negative or not finite.
pub fn set_loads(scene: &mut Scene, loads: &Loads) -> Result<(), ModelError> {
    for (name, &force) in loads {
        if !scene.loads.iter().any(|l| &l.muscle == name) {
            return Err(ModelError::invalid(
                "<scene>",
                format!("muscle {name:?}"),
                "the scene has no load of that muscle",
            ));
        }
        if !(force.is_finite() && force >= 0.0) {
            return Err(ModelError::invalid(
                "<scene>",
                format!("muscle {name:?}"),
                format!("force must be finite and >= 0 N, is {force}"),
            ));
        }
    }
    for l in &mut scene.loads {
        l.force = loads.get(&l.muscle).copied().unwrap_or(0.0);
    }
    Ok(())
}

fn without_pulley_radii(s: &crate::skeleton::SkeletonSpec) -> crate::skeleton::SkeletonSpec {
    let mut s = s.clone();
    for p in &mut s.pulleys {
        p.radius = 0.0;
    }
    s
}
