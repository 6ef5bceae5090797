//! `cargo xtask posture`: the free finger on the command line. Its result file carries what
//! the library's solve gives, bit for bit (the command only parses, prints and writes), with
//! its inputs and warnings; bad options and a joint nothing holds exit non-zero, name the
//! option or the joint, and write nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use extensor_model::free_posture::{FreeFingerLoads, FreePostureOptions, solve_free_posture};
use extensor_model::network::Model;
use extensor_model::passive::PassiveModel;
use extensor_model::skeleton::Posture;

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("extensor-posture-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_result_file_is_the_library_solve_with_its_inputs() {
    let dir = temp_dir("ok");
    let out = dir.join("rest.json");
    let o = xtask(&[
        "posture",
        "--model",
        "full",
        "--muscles",
        "EDC=2.9",
        "--start",
        "mid-flexion",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("dip_flexion") && stdout.contains("stable"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["schema"], "extensor-posture/1");
    assert_eq!(v["stable"], true);
    assert_eq!(v["network"]["start"], "drape");
    let roles: Vec<&str> = v["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["role"].as_str().unwrap())
        .collect();
    assert_eq!(roles, ["model", "skeleton", "postures", "passive"]);
    // The caveat on the DIP curve is repeated in the result.
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("mistranscribed"))
    );
    let model = Model::load(&repo().join("data/models/full.json")).unwrap();
    let passive = PassiveModel::read(&repo().join("data/passive/kamper2002.json")).unwrap();
    let loads = FreeFingerLoads {
        muscles: [("EDC".to_string(), 2.9)].into_iter().collect(),
        ..Default::default()
    };
    let rest = solve_free_posture(
        &model,
        &loads,
        &passive,
        Posture::new(45.0, 45.0, 10.0),
        &FreePostureOptions::default(),
    )
    .unwrap();
    let p = rest.evaluation.posture;
    let joints = v["joints"].as_array().unwrap();
    for (k, angle) in [p.mcp, p.pip, p.dip].iter().enumerate() {
        assert_eq!(joints[k]["angle_deg"].as_f64().unwrap(), *angle);
        assert_eq!(
            joints[k]["residual_nmm"].as_f64().unwrap(),
            rest.evaluation.residual_nmm[k]
        );
        assert!(rest.evaluation.residual_nmm[k].abs() < 1e-3);
    }
    assert_eq!(v["iterations"].as_u64().unwrap() as usize, rest.iterations);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_options_and_an_unheld_joint_are_named_and_nothing_is_written() {
    let dir = temp_dir("bad");
    let out = dir.join("rest.json");
    let out_s = out.to_str().unwrap();
    let base = ["posture", "--model", "full", "--load", "2.9"];
    let case = |extra: &[&str], expect: &[&str]| {
        let args: Vec<&str> = base
            .iter()
            .chain(extra)
            .chain(&["--out", out_s])
            .copied()
            .collect();
        let o = xtask(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        for e in expect {
            assert!(err.contains(e), "{extra:?}: {err}");
        }
        assert!(!out.exists(), "{extra:?} wrote a result");
    };
    case(
        &["--fingertip-force", "1,2"],
        &["--fingertip-force", "three finite numbers"],
    );
    case(&["--torque-offset", "a,b,c"], &["--torque-offset"]);
    case(
        &["--passive", "kamper"],
        &["--passive \"kamper\"", "kamper2002"],
    );
    case(&["--start", "105,10,10"], &["start", "mcp_flexion"]);
    case(&["--tolerance", "0"], &["--tolerance"]);
    // A DIP with no passive moment under the FDS alone (which inserts on P2): nothing holds
    // it, and the error says so.
    let text = std::fs::read_to_string(repo().join("data/passive/kamper2002.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["joints"]["dip_flexion"]["curve"] = serde_json::json!({"kind": "none"});
    let passive = dir.join("no_dip.json");
    std::fs::write(&passive, serde_json::to_string(&file).unwrap()).unwrap();
    let o = xtask(&[
        "posture",
        "--model",
        "full",
        "--muscles",
        "FDS=2.9",
        "--passive",
        passive.to_str().unwrap(),
        "--out",
        out_s,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("dip_flexion") && err.contains("no restoring torque"),
        "{err}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A lesion on the command line: the rest is the library's solve of the lesioned model
/// (`lesion::apply`, then the free finger), and the result records the lesion, its effects
/// and its file.
#[test]
fn a_lesioned_rest_is_the_library_solve_of_the_lesioned_model_and_records_it() {
    let dir = temp_dir("lesion");
    let out = dir.join("mallet.json");
    let lesions = repo().join("experiments/lesions/mallet.json");
    let o = xtask(&[
        "posture",
        "--model",
        "full",
        "--muscles",
        "EDC=2.9",
        "--lesions",
        lesions.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(
        v["provenance"]["lesions"][0], "rupture:terminal_tendon@0.5",
        "{v}"
    );
    assert!(
        v["lesions"]["effects"]
            .as_array()
            .is_some_and(|e| !e.is_empty())
    );
    assert!(
        v["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|i| i["role"] == "lesions")
    );
    let model = Model::load(&repo().join("data/models/full.json")).unwrap();
    let spec = extensor_model::lesion::Lesion::parse("rupture:terminal_tendon").unwrap();
    let start = Posture::new(10.0, 10.0, 10.0);
    let lesioned = extensor_model::lesion::apply(&model, &[spec], start).unwrap();
    let passive = PassiveModel::read(&repo().join("data/passive/kamper2002.json")).unwrap();
    let loads = FreeFingerLoads {
        muscles: [("EDC".to_string(), 2.9)].into_iter().collect(),
        fingertip_force_n: None,
        offset_nmm: [0.0; 3],
    };
    let rest = solve_free_posture(
        &lesioned.model,
        &loads,
        &passive,
        start,
        &FreePostureOptions::default(),
    )
    .unwrap();
    let dip = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["joint"] == "dip_flexion")
        .unwrap();
    assert_eq!(dip["angle_deg"].as_f64(), Some(rest.evaluation.posture.dip));
    // Nothing of the network reaches P3.
    assert_eq!(dip["network_nmm"].as_f64().map(f64::abs), Some(0.0));
    std::fs::remove_dir_all(&dir).unwrap();
}
