//! One equilibrium per question (docs/design.md, "One equilibrium per question"). In
//! flexion the full and trivial models have more than one stable equilibrium (the EDC on
//! either side of the MCP head's crest, a restraint taut on one side or the other), and a
//! warm start lands on the one nearest it: when the Monte Carlo started each set from the
//! nominal solution and each muscle pattern from its parent, a set's or a pattern's answer
//! depended on the path that led to it, and a cold solve of the same scene could find
//! another. The rule (extensor_model::equilibrium): a question's equilibrium is the one
//! reached from its own drape. These tests pin it on a reduced Monte Carlo (4 sets,
//! extension and flexion, both loads) and on the feasible sets' patterns (both models in
//! flexion, and a perturbed set): whether the questions come cold, after either neighbour
//! (one solver solving them in order, forward or reverse, or given the neighbour's
//! equilibrium as the fallback), in a shuffled order or on one or two threads, each gets
//! the same equilibrium, that of a plain cold solve of its scene, while plain warm solves
//! from the same neighbours land on another in some of them (so the tests would see the
//! path come back).
//!
//! "The same" is to the solver's tolerance: a residual below 1e-6 N per node leaves a force
//! off by 1e-6 N times the local compliance ratio. Over the study's Monte Carlo, feasible-set
//! and identification solves, two solves of one equilibrium (their forces the same once both
//! were polished to 3e-10 N) agreed to 1.4e-5 N in every element tension, attachment force
//! and the fingertip force, but where a restraint held a nearly free tendon (a sagittal band
//! with the EDC off: 4.9e-4 N, a ratio of ~500), and to 5.1e-4 N mm in every joint torque;
//! two distinct equilibria came as close as 2.8e-4 N in some force. The ranges overlap, so
//! two solves are compared as [`distinct`] does: once both are polished to 1e-9 N, where one
//! equilibrium's forces agree to ~5e-7 N, they are one equilibrium when every force agrees
//! to [`FORCE_N`] and every torque to [`TORQUE_NMM`]. The rule's own answers are compared
//! bit for bit.

use std::path::Path;
use std::sync::Arc;

use extensor_model::network::{Loads, Model, Params, assemble, carry_positions};
use extensor_model::scene::Scene;
use extensor_model::skeleton::Posture;
use extensor_model::{Equilibrium, SceneSolver, SolverOptions, Start};
use extensor_montecarlo::feasible::{
    PatternSet, is_on, pattern_name, pattern_order, solve_patterns,
};
use extensor_montecarlo::perturb::params_of;
use extensor_montecarlo::{Geometry, MonteCarloExperiment, Sampler, SetResult, Study, find_fibers};

/// Two solves polished to 1e-9 N are of one equilibrium when every element tension,
/// attachment force and the fingertip force agree to this (N).
const FORCE_N: f64 = 1e-4;
/// ... and every joint torque to this (N mm).
const TORQUE_NMM: f64 = 1e-3;

fn experiment() -> MonteCarloExperiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/montecarlo.json");
    MonteCarloExperiment::parse(&std::fs::read_to_string(&path).unwrap(), "montecarlo.json")
        .unwrap()
}

fn model(name: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    Model::load(&dir.join(format!("{name}.json"))).unwrap()
}

fn rebuilt(name: &'static str) -> Geometry {
    Geometry::Rebuilt(Arc::new(move |s| {
        extensor_anatomy::models::build(name, s)
            .expect("a built-in model")
            .map_err(|e| e.to_string())
    }))
}

const EXTENSION: Posture = Posture {
    mcp: 10.0,
    pip: 10.0,
    dip: 10.0,
    abd: 0.0,
};
const FLEXION: Posture = Posture {
    mcp: 90.0,
    pip: 90.0,
    dip: 80.0,
    abd: 0.0,
};

/// Where two equilibria of one scene differ beyond [`FORCE_N`] or [`TORQUE_NMM`], or `None`.
fn differs(a: &Equilibrium, b: &Equilibrium) -> Option<String> {
    let (ra, rb) = (&a.readout, &b.readout);
    for (i, (x, y)) in ra.tensions.iter().zip(&rb.tensions).enumerate() {
        if (x - y).abs() > FORCE_N {
            return Some(format!("element {i}: tension {x} vs {y} N"));
        }
    }
    for (n, f) in &ra.attachment_forces {
        let g = rb.attachment_forces[n];
        if (f - g).norm() > FORCE_N {
            return Some(format!("node {n}: attachment force {f} vs {g} N"));
        }
    }
    for (j, t) in &ra.joint_torques {
        let u = rb.joint_torques[j];
        if (t - u).abs() > TORQUE_NMM {
            return Some(format!("{j}: torque {t} vs {u} N mm"));
        }
    }
    if let (Some(f), Some(g)) = (&ra.fingertip, &rb.fingertip)
        && (f.force - g.force).norm() > FORCE_N
    {
        return Some(format!("fingertip force {} vs {} N", f.force, g.force));
    }
    None
}

/// Where `a` and `b`, equilibria of `scene`, are two distinct equilibria: where they still
/// differ (see [`differs`]) once both are polished to 1e-9 N (a warm solve from each).
fn distinct(scene: &Scene, a: &Equilibrium, b: &Equilibrium) -> Option<String> {
    differs(a, b)?;
    let tight = SolverOptions {
        tolerance: 1e-9,
        ..SolverOptions::default()
    };
    let mut solver = SceneSolver::new(scene);
    let pa = solver.solve(scene, Some(&a.positions), &tight).unwrap();
    let pb = solver.solve(scene, Some(&b.positions), &tight).unwrap();
    differs(&pa, &pb)
}

/// A cold solve of `scene` with a fresh solver: the rule's answer, by definition.
fn cold(scene: &Scene, opts: &SolverOptions) -> Equilibrium {
    SceneSolver::new(scene).solve(scene, None, opts).unwrap()
}

/// The study's loads at `load` N.
fn loads(exp: &MonteCarloExperiment, load: f64) -> Loads {
    exp.muscles.iter().map(|m| (m.clone(), load)).collect()
}

/// Every set's scene per posture and load, and the set's skeleton.
struct SetScenes {
    scenes: Vec<Vec<Scene>>,
    model: Model,
}

#[test]
fn every_monte_carlo_question_gets_its_drapes_equilibrium_in_any_order() {
    let mut exp = experiment();
    exp.postures = vec!["extension".into(), "flexion".into()];
    let postures = vec![
        ("extension".to_string(), EXTENSION),
        ("flexion".to_string(), FLEXION),
    ];
    let opts = SolverOptions::default();
    let study = Study::new(
        model("full"),
        Params::none(),
        exp.clone(),
        postures.clone(),
        opts,
        rebuilt("full"),
    )
    .unwrap();
    let sets: Vec<usize> = (0..4).collect();
    let run = |ids: &[usize], threads: usize| -> Vec<SetResult> {
        let mut r = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| study.run(ids, &|| {}).unwrap());
        r.sort_by_key(|s| s.set_id);
        r
    };
    // Forward and reverse on one thread (one solver, each set right after a neighbour),
    // shuffled, each set alone, and on two threads.
    let forward = run(&sets, 1);
    let orders: [(&str, Vec<SetResult>); 4] = [
        ("reverse", run(&[3, 2, 1, 0], 1)),
        ("shuffled", run(&[2, 0, 3, 1], 1)),
        (
            "each alone",
            sets.iter().flat_map(|&k| run(&[k], 1)).collect(),
        ),
        ("two threads", run(&sets, 2)),
    ];
    for (label, r) in &orders {
        for (a, b) in forward.iter().zip(r) {
            assert_eq!(a.fibers, b.fibers, "{label}, set {}", a.set_id);
            assert_eq!(a.bundles, b.bundles, "{label}, set {}", a.set_id);
            assert_eq!(a.stats, b.stats, "{label}, set {}", a.set_id);
        }
    }
    // Every question against a cold solve of its scene, and against the neighbours.
    let scenes: Vec<SetScenes> = sets
        .iter()
        .map(|&k| {
            let model = study.set_model(k, &study.draws(k)).unwrap();
            let scenes = postures
                .iter()
                .map(|(_, p)| {
                    exp.loads_n
                        .iter()
                        .map(|&l| assemble(&model, *p, &loads(&exp, l)).unwrap())
                        .collect()
                })
                .collect();
            SetScenes { scenes, model }
        })
        .collect();
    let fibers = find_fibers(&scenes[0].scenes[0][0], &exp.bundles).unwrap();
    let mut elsewhere = Vec::new();
    for (k, set) in scenes.iter().enumerate() {
        assert!(forward[k].failures.is_empty(), "{:?}", forward[k].failures);
        for (pi, (pname, posture)) in postures.iter().enumerate() {
            for (li, &load) in exp.loads_n.iter().enumerate() {
                let scene = &set.scenes[pi][li];
                let question = format!("set {k} {pname} {load} N");
                let c = cold(scene, &opts);
                // The batch's fibre forces are the cold solve's, bit for bit.
                let row =
                    |f: &extensor_montecarlo::FiberForce| f.posture == *pname && f.load_n == load;
                let batch: Vec<f64> = forward[k]
                    .fibers
                    .iter()
                    .filter(|f| row(f))
                    .map(|f| f.force_n)
                    .collect();
                let of_cold: Vec<f64> = fibers
                    .iter()
                    .map(|f| {
                        f.elements
                            .iter()
                            .map(|&e| c.readout.tensions[e])
                            .sum::<f64>()
                            / f.elements.len() as f64
                    })
                    .collect();
                assert_eq!(batch, of_cold, "{question}");
                // The neighbours' equilibria (the previous and the next set, the nominal
                // model's: what a warm start carried over), as fallbacks and as warm starts.
                let mut starts = vec![(
                    "the nominal solution".to_string(),
                    carry_positions(
                        &study.nominal[pi][li].positions,
                        &study.base_model.skeleton,
                        &set.model.skeleton,
                        *posture,
                        60.0,
                    ),
                )];
                for j in [k.wrapping_sub(1), k + 1] {
                    if let Some(n) = scenes.get(j) {
                        let e = cold(&n.scenes[pi][li], &opts);
                        starts.push((
                            format!("set {j}"),
                            carry_positions(
                                &e.positions,
                                &n.model.skeleton,
                                &set.model.skeleton,
                                *posture,
                                60.0,
                            ),
                        ));
                    }
                }
                let mut solver = SceneSolver::new(scene);
                for (from, start) in &starts {
                    let rule = solver.equilibrium(scene, Some(start), &opts).unwrap();
                    assert_eq!(rule.start, Start::Drape, "{question}");
                    assert_eq!(differs(&rule, &c), None, "{question}, after {from}");
                    assert_eq!(rule, c, "{question}, after {from}");
                    let warm = solver.solve(scene, Some(start), &opts).unwrap();
                    if let Some(d) = distinct(scene, &warm, &c) {
                        elsewhere.push(format!("{question} warm from {from}: {d}"));
                    }
                }
            }
        }
    }
    eprintln!(
        "warm starts that found another equilibrium:\n{}",
        elsewhere.join("\n")
    );
    assert!(
        !elsewhere.is_empty(),
        "no warm start found another equilibrium: the models may have lost the flexion's \
         second equilibria these questions showed, and this test no longer shows the rule \
         at work (pick other sets)"
    );
}

/// The patterns of one group (model, posture, load) solved by the batch (its all-on pattern
/// also with `start`, a neighbour's equilibrium, as the fallback), and again one by one in a
/// shuffled order by the rule, each given the pattern solved before it as the fallback: the
/// same points bit for bit, each that of a cold solve. Returns where plain warm solves (from
/// the pattern solved before it, in the shuffled order, or from its parent, one muscle more)
/// found another equilibrium.
fn check_group(
    label: &str,
    model: &Model,
    posture: Posture,
    load: f64,
    start: Option<&[nalgebra::Point3<f64>]>,
) -> (PatternSet, Vec<String>) {
    let muscles: Vec<String> = ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let n = muscles.len();
    let opts = SolverOptions::default();
    let solve = |start| {
        solve_patterns(
            model,
            posture,
            load,
            &muscles,
            "medial_tendon",
            "terminal_tendon",
            &opts,
            start,
        )
        .unwrap()
    };
    let batch = solve(None);
    assert!(batch.failures.is_empty(), "{label}: {:?}", batch.failures);
    assert_eq!(
        solve(start).points,
        batch.points,
        "{label}: the all-on pattern given a neighbour's equilibrium"
    );
    let loads_of = |bits: u32| -> Loads {
        muscles
            .iter()
            .enumerate()
            .map(|(i, m)| (m.clone(), if is_on(bits, n, i) { load } else { 0.0 }))
            .collect()
    };
    // The question's scene: the network the pattern's muscles reach (the trivial model's
    // intrinsics alone do not reach its EDC and medial band).
    let scene_of = |bits: u32| {
        let on: Vec<String> = (0..n)
            .filter(|&i| is_on(bits, n, i))
            .map(|i| muscles[i].clone())
            .collect();
        let reached = model.restricted_to(&on);
        let loads: Loads = loads_of(bits)
            .into_iter()
            .filter(|(m, _)| reached.file.muscles.iter().any(|x| &x.name == m))
            .collect();
        assemble(&reached, posture, &loads).unwrap()
    };
    let mut shuffled: Vec<u32> = pattern_order(n).into_iter().filter(|&b| b != 0).collect();
    // A fixed shuffle (no dependence on a generator's version).
    shuffled.sort_by_key(|&b| (b * 7 + 3) % 16);
    let mut solver = SceneSolver::new(&scene_of(15));
    // The equilibrium of the pattern solved before (the neighbour in the shuffled order).
    let mut previous: Option<Vec<nalgebra::Point3<f64>>> = None;
    let mut by_bits: Vec<Option<Equilibrium>> = vec![None; 16];
    let mut elsewhere = Vec::new();
    for &bits in &shuffled {
        let scene = scene_of(bits);
        let name = pattern_name(bits, n);
        let rule = solver
            .equilibrium(&scene, previous.as_deref(), &opts)
            .unwrap();
        let c = cold(&scene, &opts);
        assert_eq!(rule, c, "{label} {name}");
        let point = batch
            .points
            .iter()
            .find(|p| p.pattern.bits() == bits)
            .unwrap();
        let force = |s: &str| {
            c.readout
                .structure_attachment_forces
                .get(s)
                .map_or(0.0, |f| f.norm())
        };
        let (medial, terminal) = (force("medial_tendon"), force("terminal_tendon"));
        assert_eq!(
            (point.medial_n, point.terminal_n),
            (medial, terminal),
            "{label} {name}"
        );
        assert_eq!(point.torques_nmm, c.readout.joint_torques, "{label} {name}");
        if let Some(before) = previous.as_ref().filter(|p| p.len() == scene.nodes.len()) {
            let warm = solver.solve(&scene, Some(before), &opts).unwrap();
            if let Some(d) = distinct(&scene, &warm, &c) {
                elsewhere.push(format!("{label} {name} warm from the pattern before: {d}"));
            }
        }
        previous = Some(c.positions.clone());
        by_bits[bits as usize] = Some(c);
    }
    for &bits in &shuffled {
        let Some(parent) = extensor_montecarlo::feasible::pattern_parent(bits, n) else {
            continue;
        };
        let scene = scene_of(bits);
        let from = &by_bits[parent as usize].as_ref().unwrap().positions;
        if from.len() != scene.nodes.len() {
            continue;
        }
        let warm = solver.solve(&scene, Some(from), &opts).unwrap();
        if let Some(d) = distinct(&scene, &warm, by_bits[bits as usize].as_ref().unwrap()) {
            elsewhere.push(format!(
                "{label} {} warm from its parent: {d}",
                pattern_name(bits, n)
            ));
        }
    }
    (batch, elsewhere)
}

#[test]
fn every_muscle_pattern_gets_its_drapes_equilibrium_in_any_order() {
    let study_muscles: Vec<String> = ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let full = model("full").restricted_to(&study_muscles);
    let trivial = model("trivial").restricted_to(&study_muscles);
    // A perturbed set of the Monte Carlo experiment, rebuilt on its bones (set 9: in flexion
    // at 5.9 N its parent's start found another equilibrium for pattern 1011).
    let exp = experiment();
    let raw = model("full");
    let draws = Sampler::new(&exp, &raw).unwrap().draws(9);
    let set = rebuilt("full")
        .apply(&params_of(&Params::none(), &draws), &raw, "set 9")
        .unwrap()
        .restricted_to(&study_muscles);
    let mut elsewhere = Vec::new();
    // Each group's all-on pattern is also given a neighbour's all-on equilibrium (the other
    // load's, the other posture's) as its fallback.
    let (full_flexion, e) = check_group("full flexion 2.9 N", &full, FLEXION, 2.9, None);
    elsewhere.extend(e);
    let neighbour = full_flexion.all_on.clone();
    let (_, e) = check_group(
        "full flexion 5.9 N",
        &full,
        FLEXION,
        5.9,
        neighbour.as_deref(),
    );
    elsewhere.extend(e);
    let (_, e) = check_group("trivial flexion 5.9 N", &trivial, FLEXION, 5.9, None);
    elsewhere.extend(e);
    let (_, e) = check_group(
        "set 9 flexion 5.9 N",
        &set,
        FLEXION,
        5.9,
        neighbour.as_deref(),
    );
    elsewhere.extend(e);
    eprintln!(
        "warm starts that found another equilibrium:\n{}",
        elsewhere.join("\n")
    );
    assert!(
        !elsewhere.is_empty(),
        "no warm start found another equilibrium: the models may have lost the flexion's \
         second equilibria these patterns showed, and this test no longer shows the rule at \
         work"
    );
}
