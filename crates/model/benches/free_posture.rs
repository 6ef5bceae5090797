//! The free finger: one solve for the joint angles (outer Newton iterations, each with its
//! network solves) of the full and trivial models, under the EDC alone and under the study's
//! set (EDC, UI, RI, LU) at 2.9 N, from the study's extension and mid-flexion, with the
//! default passive moments (data/passive/kamper2002.json). Run with
//! `cargo bench -p extensor-model --features bench --bench free_posture`.
#![allow(missing_docs)] // criterion_group! generates undocumented public items

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use extensor_model::free_posture::{FreeFingerLoads, FreePostureOptions, solve_free_posture};
use extensor_model::network::{Loads, Model};
use extensor_model::passive::PassiveModel;
use extensor_model::skeleton::Posture;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let passive = PassiveModel::read(&root.join("data/passive/kamper2002.json")).unwrap();
    let opts = FreePostureOptions::default();
    let edc: Loads = [("EDC".to_string(), 2.9)].into_iter().collect();
    let study: Loads = ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|m| (m.to_string(), 2.9))
        .collect();
    for name in ["full", "trivial"] {
        let model = Model::load(&root.join(format!("data/models/{name}.json"))).unwrap();
        for (load_name, muscles) in [("EDC", &edc), ("study set", &study)] {
            let loads = FreeFingerLoads {
                muscles: muscles.clone(),
                ..Default::default()
            };
            let mut group = c.benchmark_group(format!("free posture/{name}/{load_name}"));
            group.sample_size(10);
            for (start_name, start) in [
                ("from extension", Posture::new(10.0, 10.0, 10.0)),
                ("from mid-flexion", Posture::new(45.0, 45.0, 10.0)),
            ] {
                let rest = solve_free_posture(&model, &loads, &passive, start, &opts).unwrap();
                let p = rest.evaluation.posture;
                eprintln!(
                    "{name}/{load_name} {start_name}: MCP {:.2}, PIP {:.2}, DIP {:.2} deg, \
                     largest residual {:.1e} N·mm, {} iterations, {} network solves, \
                     eigenvalues {:.1?} N·mm/rad",
                    p.mcp,
                    p.pip,
                    p.dip,
                    rest.evaluation.max_residual_nmm(),
                    rest.iterations,
                    rest.inner_solves,
                    rest.stiffness.eigenvalues
                );
                group.bench_function(start_name, |b| {
                    b.iter(|| {
                        black_box(
                            solve_free_posture(&model, &loads, &passive, start, &opts).unwrap(),
                        )
                    })
                });
            }
            group.finish();
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
