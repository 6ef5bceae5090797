//! Small scenes built by hand for the physics tests.

use extensor_model::Scene;
use extensor_model::geometry::Shape;
use extensor_model::scene::{SceneElement, SceneLoad, SceneNode, SceneObstacle};
use nalgebra::Point3;

/// Builds scenes node by node.
pub struct Builder {
    pub scene: Scene,
}

impl Builder {
    pub fn new(kappa: f64) -> Builder {
        Builder {
            scene: Scene {
                schema: Scene::SCHEMA.into(),
                kappa,
                nodes: vec![],
                elements: vec![],
                obstacles: vec![],
                contacts: vec![],
                loads: vec![],
                joints: vec![],
                fingertip: None,
                solution: None,
            },
        }
    }

    pub fn node(&mut self, p: [f64; 3], fixed: bool) -> usize {
        let i = self.scene.nodes.len();
        self.scene.nodes.push(SceneNode {
            name: format!("n{i}"),
            position: p,
            fixed,
            body: fixed.then(|| "ground".to_string()),
        });
        i
    }

    pub fn element(&mut self, a: usize, b: usize, rest: f64, k: f64) {
        self.scene.elements.push(SceneElement {
            structure: "test".into(),
            a,
            b,
            rest_length: rest,
            stiffness: k,
            fiber: None,
            string: None,
        });
    }

    /// A chain of `n` elements from node `a` to node `b` (both existing), interior nodes on
    /// the given points (or on the chord), each element of rest length `rest`.
    pub fn chain(
        &mut self,
        a: usize,
        b: usize,
        interior: &[[f64; 3]],
        rest: f64,
        k: f64,
    ) -> Vec<usize> {
        let mut ids = vec![a];
        for p in interior {
            ids.push(self.node(*p, false));
        }
        ids.push(b);
        for w in ids.windows(2) {
            self.element(w[0], w[1], rest, k);
        }
        ids
    }

    pub fn obstacle(&mut self, name: &str, body: &str, shape: Shape) -> usize {
        self.scene.obstacles.push(SceneObstacle {
            name: name.into(),
            body: body.into(),
            shape,
        });
        self.scene.obstacles.len() - 1
    }

    /// Every free node against obstacle `o`.
    pub fn contact_all(&mut self, o: usize) {
        for (i, n) in self.scene.nodes.iter().enumerate() {
            if !n.fixed {
                self.scene.contacts.push([i, o]);
            }
        }
    }

    pub fn load(&mut self, muscle: &str, node: usize, force: f64, origin: [f64; 3]) {
        self.scene.loads.push(SceneLoad {
            muscle: muscle.into(),
            node,
            force,
            origin,
        });
    }
}

/// Points on a circular arc of radius r about the z axis through `center`, angles in radians.
pub fn arc(center: [f64; 3], r: f64, from: f64, to: f64, n: usize) -> Vec<[f64; 3]> {
    (1..n)
        .map(|k| {
            let t = from + (to - from) * k as f64 / n as f64;
            [center[0] + r * t.cos(), center[1] + r * t.sin(), center[2]]
        })
        .collect()
}

/// Points on the segment from a to b (ends excluded), n pieces.
pub fn segment(a: [f64; 3], b: [f64; 3], n: usize) -> Vec<[f64; 3]> {
    (1..n)
        .map(|k| {
            let t = k as f64 / n as f64;
            [
                a[0] + (b[0] - a[0]) * t,
                a[1] + (b[1] - a[1]) * t,
                a[2] + (b[2] - a[2]) * t,
            ]
        })
        .collect()
}

pub fn p(v: [f64; 3]) -> Point3<f64> {
    Point3::from(v)
}
