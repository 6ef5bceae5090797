//! A model rebuilt on another skeleton: its new file laid out with the old topology, and
//! parameter files applied to it (the "rebuilt" rule of [`super::Layout`]'s docs).

use super::layout::Layout;
use super::model::{FIXED_NODE_DEPTH_TOLERANCE, validate_skeleton};
use super::params::{morph_point, settle_attachments};
use super::{Model, ModelFile, Params};
use crate::error::ModelError;
use crate::skeleton::SkeletonSpec;

/// How deep inside a bone, head or pulley a rebuilt model's fixed node may lie at the
/// reference posture and still be put on its surface by [`Model::relaid_on`] (mm): ten
/// times the anatomy crate's rounding of positions to 1e-4 mm, a thousandth of a shaft's
/// radius.
pub const REBUILT_SURFACE_TOLERANCE: f64 = 1e-3;

impl Model {
    /// The model described by `file` on `skeleton` (a rebuild of this model's file on
    /// another skeleton, e.g. by the anatomy crate's builder), laid out with this model's
    /// element counts.
    ///
    /// Validates the skeleton and the file as [`Model::from_parts`] does, then checks that
    /// `file` has this model's topology: the same nodes (name, bone, fixed or free), strings
    /// (name, structure, fibre number, path, obstacles) and muscles (name, node), in the same
    /// order; the error names the first that differs. A fixed node that lies deeper than the
    /// model check allows (1e-6 mm) but at most [`REBUILT_SURFACE_TOLERANCE`] inside a bone,
    /// head or pulley at the reference posture (a
    /// builder's rounding of positions, e.g. the anatomy crate's to 1e-4 mm, on a skeleton
    /// whose radii are not round numbers) is first put on its surface, as a parameter file's
    /// bones put their attachments ([`Params::apply`]); deeper is an error. Its layout keeps the element count of
    /// every span of this model and computes on `skeleton` every string's drape length, its
    /// span fractions and, for `pre_strain` strings, its rest length; a string with an
    /// explicit `rest_length` keeps the one `file` gives. Every other number (positions, E,
    /// A, kappa, muscle origins) is `file`'s: this model's parameters, if any were applied,
    /// are not carried over (see [`Params::apply_rebuilt`] for that).
    pub fn relaid_on(&self, file: ModelFile, skeleton: SkeletonSpec) -> Result<Model, ModelError> {
        let source = format!("{} rebuilt on another skeleton", self.source);
        validate_skeleton(&skeleton, &source)?;
        let mut model = Model {
            file,
            skeleton,
            source,
            layout: Layout::default(),
        };
        settle_attachments(
            &mut model,
            FIXED_NODE_DEPTH_TOLERANCE,
            REBUILT_SURFACE_TOLERANCE,
        );
        model.validate()?;
        self.check_same_topology(&model)?;
        model.layout = Layout::keeping_counts(&model, &self.layout)?;
        Ok(model)
    }

    /// Errors, naming the first difference, unless `other` has this model's nodes, strings
    /// and muscles (names, bones, fixedness, structures, fibre numbers, paths, obstacles),
    /// in the same order.
    fn check_same_topology(&self, other: &Model) -> Result<(), ModelError> {
        let (a, b) = (&self.file, &other.file);
        let differ = |location: String, message: String| {
            Err(ModelError::invalid(
                &other.source,
                location,
                format!(
                    "{message}: a rebuilt model must keep the nodes, strings and muscles of \
                     {} (the same names, in the same order)",
                    self.source
                ),
            ))
        };
        for (what, had, got) in [
            (
                "nodes",
                a.nodes.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(),
                b.nodes.iter().map(|n| n.name.as_str()).collect(),
            ),
            (
                "strings",
                a.strings.iter().map(|s| s.name.as_str()).collect(),
                b.strings.iter().map(|s| s.name.as_str()).collect(),
            ),
            (
                "muscles",
                a.muscles.iter().map(|m| m.name.as_str()).collect(),
                b.muscles
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>(),
            ),
        ] {
            // The first index at which the names differ (one list may be shorter).
            let at = (0..had.len().max(got.len())).find(|&i| had.get(i) != got.get(i));
            if let Some(i) = at {
                let named = |n: Option<&&str>| n.map_or("none".to_string(), |n| format!("{n:?}"));
                return differ(
                    format!("{what}[{i}]"),
                    format!(
                        "{} where the model it replaces has {} (it has {} {what}, that model {})",
                        named(got.get(i)),
                        named(had.get(i)),
                        got.len(),
                        had.len()
                    ),
                );
            }
        }
        for (x, y) in a.nodes.iter().zip(&b.nodes) {
            if x.body != y.body || x.fixed != y.fixed {
                let how = |n: &super::ModelNode| {
                    format!(
                        "{} on the {}",
                        if n.fixed { "fixed" } else { "free" },
                        n.body
                    )
                };
                return differ(
                    format!("node {:?}", y.name),
                    format!("{} where the model it replaces has it {}", how(y), how(x)),
                );
            }
        }
        for (x, y) in a.strings.iter().zip(&b.strings) {
            let loc = format!("string {:?}", y.name);
            if x.structure != y.structure || x.fiber != y.fiber {
                return differ(
                    loc,
                    format!(
                        "structure {:?} fibre {:?} where the model it replaces has {:?} fibre {:?}",
                        y.structure, y.fiber, x.structure, x.fiber
                    ),
                );
            }
            if x.path != y.path {
                return differ(
                    format!("{loc}, path"),
                    format!("{:?} where the model it replaces has {:?}", y.path, x.path),
                );
            }
            if x.obstacles != y.obstacles {
                return differ(
                    format!("{loc}, obstacles"),
                    format!(
                        "{:?} where the model it replaces has {:?}",
                        y.obstacles, x.obstacles
                    ),
                );
            }
        }
        for (x, y) in a.muscles.iter().zip(&b.muscles) {
            if x.node != y.node {
                return differ(
                    format!("muscle {:?}, node", y.name),
                    format!("{:?} where the model it replaces has {:?}", y.node, x.node),
                );
            }
        }
        Ok(())
    }
}

impl Params {
    /// `skeleton` with this file's bone overrides (length, shaft and head radius), each
    /// bone's pulleys carried with it as [`super::morph_bone`] carries them (their fraction
    /// of its length and their distance from its surface); pulley radius overrides are not
    /// applied (they apply to the model built on it). Errors name `file` and the bone, and
    /// what the skeleton check refuses.
    pub fn bones_on(
        &self,
        skeleton: &SkeletonSpec,
        file: &str,
    ) -> Result<SkeletonSpec, ModelError> {
        let mut out = skeleton.clone();
        for (body, p) in &self.bones {
            let Some(old) = out.dims(*body).copied() else {
                return Err(ModelError::invalid(
                    file,
                    format!("bones.{body}"),
                    "no bone of that name",
                ));
            };
            let new = p.applied_to(old);
            if new.length.is_finite() && new.length > 0.0 && new.radius.is_finite() {
                for q in out.pulleys.iter_mut().filter(|q| q.body == *body) {
                    q.center = morph_point(q.center, *body, &old, &new);
                }
            }
            *out.dims_mut(*body).expect("a bone") = new;
        }
        validate_skeleton(&out, file)?;
        Ok(out)
    }

    /// The model with these overrides applied, its geometry rebuilt on their bones: the
    /// "rebuilt" rule of [`super::Layout`]'s docs, where [`Params::apply`] is the "morphed"
    /// one. `model` must be a model as its file gives it (no parameters applied: its rest
    /// lengths are the reference the overrides are changes from), and `rebuild` must make
    /// its file on a skeleton (the builder that made it, e.g. the anatomy crate's).
    ///
    /// Without bone overrides this is [`Params::apply`] (nothing to rebuild). Otherwise:
    /// the skeleton with the bones ([`Params::bones_on`]); `rebuild` on it; the new file
    /// laid out with `model`'s topology ([`Model::relaid_on`]); then the other overrides on
    /// top: E, A, pre-strains, pulley radii and kappa as given, and each rest length as the
    /// change it makes on `model` (override - `model`'s own), added to the rebuilt model's
    /// own rest length. Errors name `file`, and what the rebuild or the checks refused.
    pub fn apply_rebuilt(
        &self,
        model: &Model,
        file: &str,
        rebuild: &dyn Fn(&SkeletonSpec) -> Result<ModelFile, String>,
    ) -> Result<Model, ModelError> {
        if self.bones.is_empty() {
            return self.apply(model, file);
        }
        let skeleton = self.bones_on(&model.skeleton, file)?;
        let new_file = rebuild(&skeleton).map_err(|e| {
            ModelError::invalid(
                file,
                "bones",
                format!(
                    "{} cannot be rebuilt on the skeleton these bones make: {e}",
                    model.source
                ),
            )
        })?;
        let relaid = model.relaid_on(new_file, skeleton)?;
        let mut out = self.rebased(model, &relaid).apply(&relaid, file)?;
        out.source = format!("{} rebuilt with {file}", model.source);
        Ok(out)
    }

    /// These overrides for `relaid` (`model` rebuilt on another skeleton): without bones
    /// (they are in its skeleton), and every rest length moved by the change of the
    /// string's own rest length from `model` to `relaid`, so that it makes the same change
    /// on `relaid` as on `model`. A structure's rest length becomes one per string (each
    /// string's own moves differently), unless the structure's pre-strain replaces it, and
    /// for strings with no rest length or pre-strain of their own (which take precedence).
    fn rebased(&self, model: &Model, relaid: &Model) -> Params {
        let mut out = self.clone();
        out.bones.clear();
        for (name, p) in &self.structures {
            let (Some(l), None) = (p.rest_length, p.pre_strain) else {
                continue;
            };
            for s in model.file.strings.iter().filter(|s| &s.structure == name) {
                let e = out.strings.entry(s.name.clone()).or_default();
                if e.rest_length.is_none() && e.pre_strain.is_none() {
                    e.rest_length = Some(l);
                }
            }
        }
        for p in out.structures.values_mut() {
            p.rest_length = None;
        }
        for (name, p) in &mut out.strings {
            let (Some(l), Some(i)) = (p.rest_length, model.string_index(name)) else {
                continue;
            };
            p.rest_length = Some(
                l + (relaid.layout.strings[i].rest_length - model.layout.strings[i].rest_length),
            );
        }
        out
    }
}
