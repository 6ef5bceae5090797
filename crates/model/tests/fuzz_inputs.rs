//! Property-based fuzzing of every input the model crate reads: model files, skeleton files,
//! parameter files and scenes. Each case mutates a real file (`data/models/full.json`,
//! `demo.json`, `data/skeleton/middle_finger.json`, `data/strains/synthetic_truth.json`, a
//! scene assembled from the demo model) or generates one at random, with extreme numbers
//! (1e308, -1e308, 9.2e18, 1e8, the limits and just past them, 0, -1, 1e-300), strings,
//! nulls, empty arrays and objects, deleted keys, duplicated array entries and swapped values,
//! and runs it through the loaders, `assemble` and `solve`. What is pinned: no input panics
//! (every rejection is an `Err`), each case finishes within a wall-clock budget (2 s by
//! default) and allocates at most a memory budget (256 MiB by default, counted by this
//! binary's global allocator), and what `assemble` writes `Scene::from_json` reads back.
//! A case that runs past the hard time limit (15 x the budget) or allocates past the hard
//! memory cap (4 x the budget) stops the whole binary with the input printed on stderr,
//! before it can exhaust the machine.
//!
//! The number of cases per property is `EXTENSOR_FUZZ_CASES` (default 256, about two
//! seconds in all); the seed is fixed (so CI always runs the same cases) unless `EXTENSOR_FUZZ_SEED`
//! is set to a number or to `random` (the seed of each property is printed with its
//! results, and with a failure); `EXTENSOR_FUZZ_BUDGET_MS` and `EXTENSOR_FUZZ_MEMORY_MB`
//! change the budgets. A long campaign (the slowest case and the largest allocation of each
//! property are printed with `--nocapture`):
//!
//! ```text
//! EXTENSOR_FUZZ_CASES=100000 EXTENSOR_FUZZ_SEED=random \
//!     cargo test -p extensor-model --test fuzz_inputs -- --nocapture
//! ```
//!
//! in the dev profile, which is optimised and keeps overflow checks and debug assertions (a
//! fuzzer wants them); `--release` runs faster but checks less.
//!
//! Failures are not persisted (`failure_persistence: None`, no `proptest-regressions/`
//! folder): a failure prints the shrunk input in words (the JSON pointers mutated and their
//! new values, and the panic's location) and the seed, which reproduce it.
//! The budgets and the JSON mutations live in `tests/support/fuzz.rs`, shared with
//! `crates/identify/tests/fuzz_strains.rs`.

use std::sync::{Mutex, OnceLock};

use extensor_model::network::{
    BoneParams, Loads, MAX_ELEMENTS, Model, ModelFile, Params, PulleyParams, StringParams, assemble,
};
use extensor_model::skeleton::{Body, Posture, SkeletonSpec};
use extensor_model::{Scene, SolverOptions, solve};
use proptest::prelude::*;
use serde_json::Value;

const FULL: &str = include_str!("../../../data/models/full.json");
const DEMO: &str = include_str!("../../../data/models/demo.json");
const SKELETON: &str = include_str!("../../../data/skeleton/middle_finger.json");
const TRUTH_PARAMS: &str = include_str!("../../../data/strains/synthetic_truth.json");

#[path = "support/fuzz.rs"]
mod fuzz;
use fuzz::*;

// ---------------------------------------------------------------------------------------
// The pipeline under test.
// ---------------------------------------------------------------------------------------

fn parse(text: &str) -> Value {
    serde_json::from_str(text).expect("a data file parses")
}

fn skeleton() -> SkeletonSpec {
    serde_json::from_str(SKELETON).expect("the skeleton parses")
}

fn full_model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        Model::from_parts(serde_json::from_str(FULL).unwrap(), skeleton()).expect("full loads")
    })
}

/// Every muscle of the model at 2.9 N.
fn loads_of(model: &Model) -> Loads {
    model
        .file
        .muscles
        .iter()
        .map(|m| (m.name.clone(), 2.9))
        .collect()
}

/// The postures a case assembles at: mostly the study's mid-flexion, sometimes anything.
fn posture() -> impl Strategy<Value = Posture> {
    prop_oneof![
        4 => Just(Posture::new(45.0, 45.0, 10.0)),
        1 => (-45.0f64..110.0, -20.0..120.0, -30.0..100.0, -30.0..30.0)
            .prop_map(|(mcp, pip, dip, abd)| Posture { mcp, pip, dip, abd }),
        1 => prop::sample::select(vec![
            Posture::new(-45.0, -20.0, -30.0),
            Posture::new(110.0, 120.0, 100.0),
            Posture::new(90.0, 90.0, 80.0),
            Posture::new(200.0, 0.0, 0.0),
            Posture { mcp: 0.0, pip: 0.0, dip: 0.0, abd: 31.0 },
        ]),
    ]
}

/// Scenes up to this many nodes are written to JSON and read back. The round trip goes
/// through `serde_json::Value`s (about 5 kB a node), so that of the largest scene the model
/// limits allow (200,000 elements, a 100 MB text) takes about 1 GB and 2-4 s: the cost of
/// the JSON layer, proportional to the scene, which the budgets of one case are not for.
const REREAD_NODES: usize = 20_000;

/// Assembles `model` at `posture`, and reads the scene back: what assemble writes must
/// read. Err(..) only for a broken property; rejections are fine.
fn assemble_and_reread(model: &Model, posture: Posture) -> Result<&'static str, String> {
    match assemble(model, posture, &loads_of(model)) {
        Ok(scene) if scene.nodes.len() > REREAD_NODES => Ok("assembled (large)"),
        Ok(scene) => match Scene::from_json(&scene.to_json(None)) {
            Ok(back) if back == scene => Ok("assembled"),
            Ok(_) => Err("the assembled scene reads back different".into()),
            Err(e) => Err(format!("the assembled scene does not read back: {e}")),
        },
        Err(e) => expect_names(&e.to_string(), &[&model.source]).map(|_| "assembly refused"),
    }
}

/// Checks that an error message starts with one of the file names it may name.
fn expect_names(message: &str, files: &[&str]) -> Result<(), String> {
    if files.iter().any(|f| message.starts_with(&format!("{f}: "))) {
        Ok(())
    } else {
        Err(format!(
            "the error {message:?} does not start with one of {files:?}"
        ))
    }
}

/// Loads a (mutated) model file and skeleton, then assembles it.
fn load_and_assemble(
    model: Value,
    skeleton: Value,
    posture: Posture,
) -> Result<&'static str, String> {
    // The shape of a file (types, keys) is serde's to refuse: a typed error either way.
    let Ok(file) = serde_json::from_value::<ModelFile>(model) else {
        return Ok("not a model file");
    };
    let Ok(skeleton) = serde_json::from_value::<SkeletonSpec>(skeleton) else {
        return Ok("not a skeleton file");
    };
    match Model::from_parts(file, skeleton) {
        Ok(model) => assemble_and_reread(&model, posture),
        Err(e) => expect_names(&e.to_string(), &["<model>", "<skeleton>"]).map(|_| "model refused"),
    }
}

// ---------------------------------------------------------------------------------------
// Properties.
// ---------------------------------------------------------------------------------------

fn model_property(name: &'static str, text: &'static str) {
    let base = parse(text);
    let skeleton = parse(SKELETON);
    fuzz(name, (mutations(), posture()), |(ms, posture), record| {
        let (doc, desc) = mutate(&base, &ms);
        let label = format!("{name}: {desc}; posture {posture:?}");
        bounded(record, label, || {
            load_and_assemble(doc, skeleton.clone(), posture)
        })
    });
}

#[test]
fn mutated_full_model_files_load_or_are_refused() {
    model_property("full.json", FULL);
}

#[test]
fn mutated_demo_model_files_load_or_are_refused() {
    model_property("demo.json", DEMO);
}

#[test]
fn mutated_skeleton_files_load_or_are_refused() {
    let base = parse(SKELETON);
    let model = parse(FULL);
    fuzz(
        "middle_finger.json",
        (mutations(), posture()),
        |(ms, posture), record| {
            let (doc, desc) = mutate(&base, &ms);
            let label = format!("middle_finger.json under full.json: {desc}; posture {posture:?}");
            bounded(record, label, || {
                load_and_assemble(model.clone(), doc, posture)
            })
        },
    );
}

fn structure_names() -> Vec<String> {
    let mut v: Vec<String> = full_model()
        .file
        .strings
        .iter()
        .map(|s| s.structure.clone())
        .collect();
    v.sort();
    v.dedup();
    v.extend(["no_such_structure".to_string(), String::new()]);
    v
}

fn string_names() -> Vec<String> {
    let mut v: Vec<String> = full_model()
        .file
        .strings
        .iter()
        .map(|s| s.name.clone())
        .collect();
    v.push("no_such_string".into());
    v
}

/// A parameter value: absent, realistic (within `realistic`), extreme, or not a number at
/// all (which only the API, not JSON, can pass).
fn param_value(realistic: std::ops::Range<f64>) -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        6 => Just(None),
        8 => realistic.prop_map(Some),
        2 => number().prop_map(Some),
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN_POSITIVE,
        ])
        .prop_map(Some),
    ]
}

fn string_params() -> impl Strategy<Value = StringParams> {
    (
        param_value(20.0..300.0),
        param_value(0.005..3.0),
        param_value(1.0..150.0),
        param_value(-0.05..0.05),
    )
        .prop_map(
            |(youngs_modulus, area, rest_length, pre_strain)| StringParams {
                youngs_modulus,
                area,
                rest_length,
                pre_strain,
            },
        )
}

fn params() -> impl Strategy<Value = Params> {
    let body = prop::sample::select(vec![
        Body::Ground,
        Body::Metacarpal,
        Body::Proximal,
        Body::Middle,
        Body::Distal,
    ]);
    let bone = (
        param_value(15.0..70.0),
        param_value(2.0..5.0),
        param_value(3.0..6.0),
    )
        .prop_map(|(length, radius, head_radius)| BoneParams {
            length,
            radius,
            head_radius,
        });
    let pulley =
        prop::sample::select(vec!["a", "b", "c", "d", "e", "f", "g", ""]).prop_map(str::to_string);
    let pulley_params = param_value(0.5..3.5).prop_map(|radius| PulleyParams { radius });
    (
        prop_oneof![19 => Just(Params::SCHEMA.to_string()), 1 => text()],
        param_value(10.0..1e5),
        prop::collection::btree_map(
            prop::sample::select(structure_names()),
            string_params(),
            0..3,
        ),
        prop::collection::btree_map(prop::sample::select(string_names()), string_params(), 0..3),
        prop::collection::btree_map(body, bone, 0..3),
        prop::collection::btree_map(pulley, pulley_params, 0..3),
    )
        .prop_map(
            |(schema, kappa, structures, strings, bones, pulleys)| Params {
                schema,
                kappa,
                structures,
                strings,
                bones,
                pulleys,
            },
        )
}

/// Applies parameters to the full model and assembles it.
fn apply_and_assemble(params: &Params, posture: Posture) -> Result<&'static str, String> {
    match params.apply(full_model(), "params.json") {
        Ok(model) => assemble_and_reread(&model, posture),
        Err(e) => expect_names(&e.to_string(), &["params.json", "<model> with params.json"])
            .map(|_| "params refused"),
    }
}

#[test]
fn random_parameter_files_apply_or_are_refused() {
    full_model();
    fuzz(
        "random params",
        (params(), posture()),
        |(params, posture), record| {
            let label = format!("params {}; posture {posture:?}", params_json(&params));
            bounded(record, label, || apply_and_assemble(&params, posture))
        },
    );
}

/// A parameter set as JSON, where it has one (NaN and infinities print as null).
fn params_json(p: &Params) -> String {
    let mut s = serde_json::to_string(p).unwrap_or_default();
    let nan = |o: Option<f64>| o.is_some_and(|v| !v.is_finite());
    let any_nan = p.kappa.is_some_and(|v| !v.is_finite())
        || p.structures.values().chain(p.strings.values()).any(|s| {
            nan(s.youngs_modulus) || nan(s.area) || nan(s.rest_length) || nan(s.pre_strain)
        })
        || p.bones
            .values()
            .any(|b| nan(b.length) || nan(b.radius) || nan(b.head_radius))
        || p.pulleys.values().any(|q| nan(q.radius));
    if any_nan {
        s.push_str(&format!(" (in memory: {p:?})"));
    }
    s
}

#[test]
fn mutated_parameter_files_apply_or_are_refused() {
    full_model();
    let base = parse(TRUTH_PARAMS);
    fuzz(
        "synthetic_truth.json",
        (mutations(), posture()),
        |(ms, posture), record| {
            let (doc, desc) = mutate(&base, &ms);
            let label = format!("synthetic_truth.json: {desc}; posture {posture:?}");
            bounded(record, label, || {
                let Ok(params) = serde_json::from_value::<Params>(doc) else {
                    return Ok("not a parameter file");
                };
                apply_and_assemble(&params, posture)
            })
        },
    );
}

/// The demo model assembled at mid-flexion with EDC at 2.9 N, as JSON.
fn demo_scene() -> Value {
    let model = Model::from_parts(serde_json::from_str(DEMO).unwrap(), skeleton()).unwrap();
    let scene = assemble(&model, Posture::new(45.0, 45.0, 10.0), &loads_of(&model)).unwrap();
    serde_json::to_value(&scene).unwrap()
}

fn solver_options() -> SolverOptions {
    SolverOptions {
        max_iterations: 200,
        ..Default::default()
    }
}

/// Reads a scene and solves it: a solution that comes back must be finite.
fn read_and_solve(text: &str) -> Result<&'static str, String> {
    let scene = match Scene::from_json(text) {
        Ok(s) => s,
        Err(e) => return expect_names(&e.to_string(), &["<scene>"]).map(|_| "scene refused"),
    };
    match solve(&scene, &solver_options()) {
        Ok(eq) => {
            let solution = eq.to_scene_solution(&scene);
            let finite = eq.positions.iter().all(|p| p.iter().all(|v| v.is_finite()))
                && solution.tensions.iter().all(|t| t.is_finite())
                && solution.max_residual.is_finite()
                && solution.joint_torques.values().all(|t| t.is_finite());
            if finite {
                Ok("solved")
            } else {
                Err(format!(
                    "a converged solve returned non-finite numbers (residual {})",
                    solution.max_residual
                ))
            }
        }
        Err(_) => Ok("not solved"),
    }
}

#[test]
fn the_demo_scene_solves() {
    let text = demo_scene().to_string();
    let scene = Scene::from_json(&text).unwrap();
    let eq = solve(&scene, &solver_options()).unwrap();
    assert!(eq.minimum.converged());
}

#[test]
fn mutated_scenes_solve_or_are_refused() {
    let base = demo_scene();
    fuzz("demo scene", mutations(), |ms, record| {
        let (doc, desc) = mutate(&base, &ms);
        let label = format!("demo scene: {desc}");
        bounded(record, label, || read_and_solve(&doc.to_string()))
    });
}

/// A byte-level edit of a JSON text: cut it, or splice junk in.
#[derive(Debug, Clone)]
enum TextEdit {
    Truncate(usize),
    Insert(usize, String),
    Remove(usize, usize),
}

#[test]
fn corrupted_scene_texts_are_refused() {
    let base = demo_scene().to_string();
    let edit = prop_oneof![
        any::<usize>().prop_map(TextEdit::Truncate),
        (
            any::<usize>(),
            prop_oneof![
                prop::sample::select(vec![
                    "{", "}", "[", "]", ",", ":", "\"", "\\", "-", "1e999", "null", "\u{feff}",
                    "\n"
                ])
                .prop_map(str::to_string),
                "\\PC{1,8}",
            ]
        )
            .prop_map(|(at, s)| TextEdit::Insert(at, s)),
        (any::<usize>(), 1usize..40).prop_map(|(at, n)| TextEdit::Remove(at, n)),
    ];
    fuzz(
        "scene text",
        prop::collection::vec(edit, 1..=3),
        |edits, record| {
            let mut text = base.clone();
            for e in &edits {
                match e {
                    TextEdit::Truncate(k) => text.truncate(boundary(&text, k % (text.len() + 1))),
                    TextEdit::Insert(k, s) => {
                        text.insert_str(boundary(&text, k % (text.len() + 1)), s)
                    }
                    TextEdit::Remove(k, n) => {
                        let a = boundary(&text, k % (text.len() + 1));
                        let b = boundary(&text, a + n);
                        text.replace_range(a..b, "");
                    }
                }
            }
            let label = format!("scene text edited by {edits:?}");
            bounded(record, label, || read_and_solve(&text))
        },
    );
}

/// The hostile inputs the loaders were first tested with, one by one: each is refused,
/// quickly and without a panic.
#[test]
fn the_issue_inputs_are_refused_quickly() {
    let record = Mutex::new(Record::default());
    let full = parse(FULL);
    let skel = parse(SKELETON);
    for x in [1e8, 9.2e18] {
        let mut doc = full.clone();
        doc["nodes"][0]["local"][0] = Value::from(x);
        let label = format!("full.json with /nodes/0/local/0 = {x}");
        bounded(&record, label.clone(), || {
            let file: ModelFile = serde_json::from_value(doc).unwrap();
            match Model::from_parts(file, serde_json::from_value(skel.clone()).unwrap()) {
                Ok(_) => Err("accepted".into()),
                Err(_) => Ok("refused"),
            }
        })
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    }
    let rest: Params = serde_json::from_value(serde_json::json!({
        "schema": "extensor-params/1",
        "structures": {"extensor_medial_band": {"rest_length": 1e9}}
    }))
    .unwrap();
    let pulley: Params = serde_json::from_value(serde_json::json!({
        "schema": "extensor-params/1", "pulleys": {"b": {"radius": 1e6}}
    }))
    .unwrap();
    for p in [rest, pulley] {
        let label = format!("params {}", params_json(&p));
        bounded(&record, label.clone(), || {
            match p.apply(full_model(), "params.json") {
                Ok(_) => Err("accepted".into()),
                Err(_) => Ok("refused"),
            }
        })
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    }
}

/// The largest model the limits let through: every string of the full model divided into
/// elements so fine that the model has just under [`MAX_ELEMENTS`] of them. Loading and
/// assembling it must stay within the budgets of one case.
#[test]
fn the_largest_model_the_limits_allow_assembles_within_budget() {
    let record = Mutex::new(Record::default());
    let mut doc = parse(FULL);
    let strings = &full_model().layout.strings;
    let per_string = (MAX_ELEMENTS / strings.len()) as f64 * 0.995;
    for (s, layout) in doc["strings"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .zip(strings)
    {
        s["element_length"] = Value::from(layout.rest_length / per_string);
    }
    let label = format!("full.json with every string in {per_string:.0} elements");
    bounded(&record, label.clone(), || {
        let file: ModelFile = serde_json::from_value(doc).unwrap();
        let model = Model::from_parts(file, skeleton()).map_err(|e| e.to_string())?;
        let elements: usize = model
            .layout
            .strings
            .iter()
            .flat_map(|s| &s.spans)
            .map(|s| s.elements)
            .sum();
        assert!(elements > MAX_ELEMENTS * 9 / 10, "{elements} elements");
        assemble(&model, Posture::new(45.0, 45.0, 10.0), &loads_of(&model))
            .map_err(|e| e.to_string())?;
        Ok("assembled")
    })
    .unwrap_or_else(|e| panic!("{label}: {e}"));
    let r = record.into_inner().unwrap();
    println!(
        "{label}: {:?}, {:.1} MiB",
        r.slowest.0,
        r.largest.0 as f64 / 1048576.0
    );
}
