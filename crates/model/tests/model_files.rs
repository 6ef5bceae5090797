//! Model files saved anywhere: a skeleton named relative to the model file or inlined in
//! it, a byte-order mark at the start, and errors that name the key at fault.

use std::path::{Path, PathBuf};

use extensor_model::network::{Model, SkeletonRef};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "extensor-model-files-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn full() -> Model {
    Model::load(&repo().join("data/models/full.json")).expect("the full model loads")
}

/// The same model: the same file (apart from where its skeleton is), skeleton and layout.
fn assert_same_model(a: &Model, b: &Model) {
    assert_eq!(a.skeleton, b.skeleton);
    assert_eq!(a.layout, b.layout);
    let mut fa = a.file.clone();
    fa.skeleton = b.file.skeleton.clone();
    assert_eq!(fa, b.file);
}

#[test]
fn a_copied_model_whose_skeleton_is_missing_names_the_key_and_the_resolved_path() {
    let d = temp_dir("missing");
    let copy = d.join("full.json");
    std::fs::copy(repo().join("data/models/full.json"), &copy).unwrap();
    let e = Model::load(&copy).unwrap_err().to_string();
    assert!(e.contains(&copy.display().to_string()), "{e}");
    assert!(e.contains("key `skeleton`"), "{e}");
    let resolved = d.join("../skeleton/middle_finger.json");
    assert!(e.contains(&resolved.display().to_string()), "{e}");
}

#[test]
fn a_self_contained_model_loads_anywhere_as_the_same_model() {
    let model = full();
    let d = temp_dir("inline");
    let path = d.join("shared.json");
    let text = serde_json::to_string_pretty(&model.self_contained()).unwrap();
    std::fs::write(&path, text).unwrap();
    let loaded = Model::load(&path).expect("the self-contained model loads");
    assert!(matches!(loaded.file.skeleton, SkeletonRef::Inline(_)));
    assert_same_model(&loaded, &model);
}

#[test]
fn a_bad_value_in_an_inlined_skeleton_names_the_model_file_and_the_key() {
    let model = full();
    let d = temp_dir("bad-inline");
    let path = d.join("shared.json");
    let mut v = serde_json::to_value(model.self_contained()).unwrap();
    v["skeleton"]["schema"] = "not-a-skeleton".into();
    std::fs::write(&path, v.to_string()).unwrap();
    let e = Model::load(&path).unwrap_err().to_string();
    assert!(e.contains(&path.display().to_string()), "{e}");
    assert!(e.contains("skeleton"), "{e}");
    assert!(e.contains("schema"), "{e}");
}

#[test]
fn a_model_file_with_a_byte_order_mark_loads() {
    let model = full();
    let d = temp_dir("bom");
    let path = d.join("bom.json");
    let text = serde_json::to_string_pretty(&model.self_contained()).unwrap();
    std::fs::write(&path, format!("\u{feff}{}", text.replace('\n', "\r\n"))).unwrap();
    let loaded = Model::load(&path).expect("a model saved with a BOM and CRLF loads");
    assert_same_model(&loaded, &model);
}
