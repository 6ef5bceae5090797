//! Every kind of bad input gets an error that names the file and the culprit.

use extensor_model::ModelError;
use extensor_model::network::{Model, ModelFile};
use extensor_model::skeleton::SkeletonSpec;

const SKELETON: &str = include_str!("../../../../data/skeleton/middle_finger.json");

fn base_model() -> serde_json::Value {
    serde_json::json!({
        "schema": "extensor-model/1",
        "name": "t",
        "skeleton": "unused",
        "kappa": 1000.0,
        "element_length": 1.0,
        "nodes": [
            {"name": "m", "body": "metacarpal", "local": [-30.0, 5.0, 0.0]},
            {"name": "j", "body": "proximal", "local": [5.0, 4.6, 0.0]},
            {"name": "ins", "body": "middle", "local": [4.0, 4.0, 0.0], "fixed": true}
        ],
        "strings": [
            {"name": "tendon", "structure": "extensor_medial_band", "path": ["m", "j", "ins"],
             "youngs_modulus": 114.0, "area": 1.5, "pre_strain": 0.0}
        ],
        "muscles": [{"name": "EDC", "node": "m", "origin": [-100.0, 6.0, 0.0]}]
    })
}

fn load(v: serde_json::Value) -> Result<Model, ModelError> {
    let file: ModelFile = serde_json::from_value(v).expect("shape of a model file");
    let skeleton: SkeletonSpec = serde_json::from_str(SKELETON).unwrap();
    Model::from_parts(file, skeleton)
}

fn error_of(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v = base_model();
    edit(&mut v);
    load(v).expect_err("the model must be refused").to_string()
}

#[test]
fn the_base_model_is_valid() {
    load(base_model()).unwrap();
}

#[test]
fn unknown_node() {
    let e = error_of(|v| v["strings"][0]["path"][1] = "nowhere".into());
    assert!(
        e.contains("string \"tendon\"") && e.contains("unknown node \"nowhere\""),
        "{e}"
    );
}

#[test]
fn non_positive_material_and_length() {
    for (key, value) in [("youngs_modulus", 0.0), ("area", -1.0)] {
        let e = error_of(|v| v["strings"][0][key] = value.into());
        assert!(
            e.contains("string \"tendon\"") && e.contains(key) && e.contains("> 0"),
            "{e}"
        );
    }
    let e = error_of(|v| {
        v["strings"][0]
            .as_object_mut()
            .unwrap()
            .remove("pre_strain");
        v["strings"][0]["rest_length"] = (-3.0).into();
    });
    assert!(
        e.contains("string \"tendon\", rest_length") && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn non_finite_numbers() {
    // JSON has no NaN; a number too large for f64 is how a non-finite value arrives.
    let text = base_model().to_string().replace("114.0", "1e999");
    let err = serde_json::from_str::<serde_json::Value>(&text).unwrap_err();
    assert!(err.to_string().contains("number out of range"), "{err}");
    // In memory, NaN is refused where it sits.
    let mut file: ModelFile = serde_json::from_value(base_model()).unwrap();
    file.nodes[1].local[2] = f64::NAN;
    let skeleton: SkeletonSpec = serde_json::from_str(SKELETON).unwrap();
    let e = Model::from_parts(file, skeleton).unwrap_err().to_string();
    assert!(e.contains("node \"j\"") && e.contains("not finite"), "{e}");
}

#[test]
fn non_positive_radius() {
    let file: ModelFile = serde_json::from_value(base_model()).unwrap();
    let mut skeleton: SkeletonSpec = serde_json::from_str(SKELETON).unwrap();
    skeleton.pulleys[1].radius = 0.0;
    let e = Model::from_parts(file.clone(), skeleton)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("pulleys[1] \"b\".radius") && e.contains("> 0"),
        "{e}"
    );
    let mut skeleton: SkeletonSpec = serde_json::from_str(SKELETON).unwrap();
    skeleton.middle.radius = -1.0;
    let e = Model::from_parts(file, skeleton).unwrap_err().to_string();
    assert!(e.contains("middle.radius"), "{e}");
}

#[test]
fn free_node_that_no_element_reaches() {
    let e = error_of(|v| {
        v["nodes"].as_array_mut().unwrap().push(
            serde_json::json!({"name": "loose", "body": "proximal", "local": [10.0, 5.0, 0.0]}),
        )
    });
    assert!(
        e.contains("node \"loose\"") && e.contains("no string reaches"),
        "{e}"
    );
}

#[test]
fn muscle_whose_string_reaches_no_attachment() {
    let e = error_of(|v| v["nodes"][2]["fixed"] = false.into());
    assert!(
        e.contains("muscle \"EDC\"") && e.contains("reaches no fixed attachment"),
        "{e}"
    );
}

#[test]
fn unknown_body_names_the_key() {
    let text = base_model().to_string().replace("\"middle\"", "\"elbow\"");
    let err = extensor_model::Scene::from_json(&text)
        .unwrap_err()
        .to_string();
    // (Parsed as a scene it fails on the schema; as a model file, on the body.)
    assert!(err.contains("<scene>"), "{err}");
    let dir = std::env::temp_dir().join(format!("extensor-bad-body-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.json");
    std::fs::write(&path, text).unwrap();
    let e = Model::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("model.json") && e.contains("nodes[2].body") && e.contains("elbow"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The base model at its reference posture with the EDC pulling 2.9 N, as a scene.
fn good_scene() -> extensor_model::Scene {
    let model = load(base_model()).unwrap();
    let loads = [("EDC".to_string(), 2.9)].into_iter().collect();
    extensor_model::network::assemble(&model, Default::default(), &loads).unwrap()
}

#[test]
fn bad_scenes_name_the_key() {
    let good = good_scene();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["elements"][3]["b"] = 100000.into()),
            "elements[3].b",
        ),
        (
            Box::new(|v| v["elements"][0]["stiffness"] = (-1.0).into()),
            "elements[0].stiffness",
        ),
        (
            Box::new(|v| v["obstacles"][2]["radius"] = 0.0.into()),
            "obstacles[2].radius",
        ),
        (
            Box::new(|v| v["loads"][0]["node"] = 2.into()),
            "loads[0].node",
        ),
        (
            Box::new(|v| v["contacts"][5][1] = 999.into()),
            "contacts[5][1]",
        ),
        (Box::new(|v| v["kappa"] = "stiff".into()), "kappa"),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("nodes");
            }),
            "nodes",
        ),
    ];
    for (edit, key) in cases {
        let mut v = serde_json::to_value(&good).unwrap();
        edit(&mut v);
        let e = extensor_model::Scene::from_json(&v.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "error {e:?} does not name {key}");
    }
}

/// `Scene::read` parses a file in one pass that also keeps the keys a scene does not have;
/// it must read the scene exactly as the derived parse (`Scene::from_json`) does: the same
/// scene, and for bad input the same error, down to the key, line and column (an array
/// aside, see below).
#[test]
fn a_scene_file_reads_as_the_derived_parse_and_keeps_other_keys() {
    let good = good_scene();
    let dir = std::env::temp_dir().join(format!("extensor-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.json");
    let read = |text: &str| {
        std::fs::write(&path, text).unwrap();
        extensor_model::Scene::read(&path).map_err(|e| {
            e.to_string()
                .replace(&path.display().to_string(), "<scene>")
        })
    };
    let mut v = serde_json::to_value(&good).unwrap();
    v["provenance"] = serde_json::json!({"by": "a test", "seed": 7});
    v["z_note"] = "kept".into();
    let text = serde_json::to_string_pretty(&v).unwrap();
    let (scene, extra) = read(&text).unwrap();
    assert_eq!(scene, extensor_model::Scene::from_json(&text).unwrap());
    assert_eq!(
        extra,
        serde_json::json!({"provenance": {"by": "a test", "seed": 7}, "z_note": "kept"})
    );
    let bad = [
        text.replacen("\"kappa\"", "\"kappa\": 5.0,\n  \"kappa\"", 1),
        text.replacen("\"nodes\"", "\"nodez\"", 1),
        text.replacen("\"fixed\": true", "\"fixed\": 1", 1),
        text.replacen("\"schema\": \"extensor-scene/1\"", "\"schema\": 3", 1),
        text[..text.len() / 2].to_string(),
    ];
    for t in &bad {
        let derived = extensor_model::Scene::from_json(t).unwrap_err().to_string();
        assert_eq!(read(t).unwrap_err(), derived);
    }
    // The one difference: the derived parse would take the fields as an array, in order (a
    // serde artefact no scene file uses); a file must hold an object.
    assert_eq!(
        read("[]").unwrap_err(),
        "<scene>: invalid type: sequence, expected struct Scene at line 1 column 0"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
