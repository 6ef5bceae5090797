//! One equilibrium of a finger-sized network: cold from the drape, and warm after a 5 %
//! change of the loads; the one-off cold solve of `xtask solve` on the full model divided
//! into elements 1.78 times as long (456 free nodes); and a solver's set-up for each of the
//! two networks (the compiled system, the node ordering and the symbolic analysis, done once
//! per topology). Run with `cargo bench -p extensor-model --features bench --bench solve`.
#![allow(missing_docs)] // criterion_group! generates undocumented public items

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::Posture;
use extensor_model::{SceneSolver, SolverOptions};

fn model() -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    Model::load(&dir.join("full.json")).expect("data/models/full.json")
}

fn loads(n: f64) -> Loads {
    ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|m| (m.to_string(), n))
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = model();
    let opts = SolverOptions::default();
    let extension = Posture::new(10.0, 10.0, 10.0);
    // The full model's scene in extension, kept for the set-up group below.
    let mut full_extension = None;
    for (name, posture) in [
        ("extension", extension),
        ("mid-flexion", Posture::new(45.0, 45.0, 10.0)),
        ("flexion", Posture::new(90.0, 90.0, 80.0)),
    ] {
        let scene = assemble(&model, posture, &loads(2.9)).unwrap();
        let nearby = assemble(&model, posture, &loads(2.9 * 1.05)).unwrap();
        let mut solver = SceneSolver::new(&scene);
        let eq = solver.solve(&scene, None, &opts).unwrap();
        let warm = solver.solve(&nearby, Some(&eq.positions), &opts).unwrap();
        eprintln!(
            "full/{name}: cold {} iterations, warm {} iterations",
            eq.minimum.iterations, warm.minimum.iterations
        );
        let mut group = c.benchmark_group(format!("full/{name}"));
        group.sample_size(20);
        group.bench_function("cold (analysis reused)", |b| {
            b.iter(|| black_box(solver.solve(&scene, None, &opts).unwrap()))
        });
        group.bench_function("cold (with sparse analysis)", |b| {
            b.iter(|| black_box(SceneSolver::new(&scene).solve(&scene, None, &opts).unwrap()))
        });
        group.bench_function("warm (+5 % load)", |b| {
            b.iter(|| black_box(solver.solve(&nearby, Some(&eq.positions), &opts).unwrap()))
        });
        group.finish();
        if posture == extension {
            full_extension = Some(scene);
        }
    }
    // What `xtask solve` does with the README's 456-free-node scene (`xtask scene --model
    // full --posture extension --load 2.9 --element-scale 1.78`): one solve from nothing.
    let coarse = model.with_element_lengths_scaled(1.78).unwrap();
    let scene = assemble(&coarse, extension, &loads(2.9)).unwrap();
    let free = scene.nodes.iter().filter(|n| !n.fixed).count();
    let eq = extensor_model::solve(&scene, &opts).unwrap();
    eprintln!(
        "coarse/extension: {free} free nodes, cold {} iterations",
        eq.minimum.iterations
    );
    let mut group = c.benchmark_group(format!("coarse {free}/extension"));
    group.sample_size(30);
    group.bench_function("one-off cold solve", |b| {
        b.iter(|| black_box(extensor_model::solve(&scene, &opts).unwrap()))
    });
    group.finish();
    let full = full_extension.expect("the loop solved the extension");
    let mut group = c.benchmark_group("set-up");
    group.bench_function("full (819 free nodes)", |b| {
        b.iter(|| black_box(SceneSolver::new(&full)))
    });
    group.bench_function(format!("coarse ({free} free nodes)"), |b| {
        b.iter(|| black_box(SceneSolver::new(&scene)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
