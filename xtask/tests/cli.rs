//! The command line: a scene written by `cargo xtask scene` solves with `cargo xtask solve`,
//! and a bad scene makes `solve` exit non-zero, name the key at fault, and write nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

/// `cargo xtask scene --model MODEL --posture POSTURE EXTRA... --out OUT`.
fn write_scene(model: &str, posture: &str, extra: &[&str], out: &Path) -> Output {
    xtask()
        .args(["scene", "--model", model, "--posture", posture])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("extensor-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn scene_then_solve_writes_a_converged_solution() {
    let dir = temp_dir("ok");
    let scene = dir.join("s.json");
    let out = dir.join("solved.json");
    let st = write_scene("demo", "extension", &["--load", "2.9"], &scene).status;
    assert!(st.success());
    // A key of a lab's own goes through a solve unchanged.
    let mut v = read_json(&scene);
    v["lab_note"] = serde_json::json!({"specimen": "A3", "angles": [10, 20]});
    std::fs::write(&scene, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let st = xtask()
        .arg("solve")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let v = read_json(&out);
    assert_eq!(v["lab_note"]["specimen"], "A3");
    assert_eq!(v["lab_note"]["angles"][1], 20);
    // Every other key is one the scene reader knows (Scene::KEYS, which decides what is
    // written back as the lab's own).
    for k in v.as_object().unwrap().keys() {
        assert!(
            k == "lab_note" || extensor_model::Scene::KEYS.contains(&k.as_str()),
            "{k}"
        );
    }
    let sol = &v["solution"];
    assert_eq!(sol["converged"], true);
    assert!(sol["max_residual"].as_f64().unwrap() < 1e-6);
    assert!(sol["iterations"].as_u64().unwrap() > 0);
    assert_eq!(
        sol["positions"].as_array().unwrap().len(),
        v["nodes"].as_array().unwrap().len()
    );
    // The input scene was left as it was.
    let input = read_json(&scene);
    assert!(input.get("solution").is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The free nodes and the elements of any scene of `model`, from its layout: a string's span
/// of n elements between two named nodes adds n - 1 free nodes, and the free named nodes are
/// all on strings (the model checks say so).
fn layout_counts(model: &extensor_model::network::Model) -> (usize, usize) {
    let named = model.file.nodes.iter().filter(|n| !n.fixed).count();
    let elements: Vec<usize> = model
        .layout
        .strings
        .iter()
        .flat_map(|s| s.spans.iter().map(|span| span.elements))
        .collect();
    (
        named + elements.iter().map(|n| n - 1).sum::<usize>(),
        elements.iter().sum(),
    )
}

/// `--element-scale` divides the strings more coarsely: the scene of the full model at 1.78
/// has the free nodes and elements the model's layout gives at that scale (the library's
/// `Model::with_element_lengths_scaled`), fewer than at 1; a scale that is not a factor > 0
/// is named and nothing is written.
#[test]
fn element_scale_makes_a_coarser_scene() {
    let dir = temp_dir("scale");
    let counts = |v: &serde_json::Value| {
        let nodes = v["nodes"].as_array().unwrap();
        (
            nodes.iter().filter(|n| n["fixed"] == false).count(),
            v["elements"].as_array().unwrap().len(),
        )
    };
    let (model, coarse) = (dir.join("model.json"), dir.join("coarse.json"));
    assert!(
        write_scene("full", "extension", &[], &model)
            .status
            .success()
    );
    let scale = ["--element-scale", "1.78"];
    assert!(
        write_scene("full", "extension", &scale, &coarse)
            .status
            .success()
    );
    let full = extensor_model::network::Model::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/models/full.json"),
    )
    .unwrap();
    let scaled = full.with_element_lengths_scaled(1.78).unwrap();
    let (at_1, at_178) = (counts(&read_json(&model)), counts(&read_json(&coarse)));
    assert_eq!(at_1, layout_counts(&full));
    assert_eq!(at_178, layout_counts(&scaled));
    assert!(
        at_178.0 < at_1.0 && at_178.1 < at_1.1,
        "{at_178:?} vs {at_1:?}"
    );
    let bad = dir.join("bad.json");
    let res = write_scene("full", "extension", &["--element-scale", "-1"], &bad);
    assert!(!res.status.success());
    assert!(String::from_utf8_lossy(&res.stderr).contains("--element-scale -1"));
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_scene_exits_non_zero_names_the_key_and_writes_nothing() {
    let dir = temp_dir("bad");
    let scene = dir.join("s.json");
    let st = write_scene("demo", "10,20,30", &["--load", "1"], &scene).status;
    assert!(st.success());
    let mut v = read_json(&scene);
    v["elements"][4]["rest_length"] = (-2.0).into();
    let text = serde_json::to_string(&v).unwrap();
    std::fs::write(&scene, &text).unwrap();
    let out = dir.join("never.json");
    for target in [Some(&out), None] {
        let mut cmd = xtask();
        cmd.arg("solve").arg(&scene);
        if let Some(o) = target {
            cmd.arg("--out").arg(o);
        }
        let res = cmd.output().unwrap();
        assert!(!res.status.success());
        let err = String::from_utf8_lossy(&res.stderr);
        assert!(err.contains("elements[4].rest_length"), "stderr: {err}");
        assert!(err.contains("s.json"), "stderr names the file: {err}");
    }
    assert!(!out.exists());
    // Solving in place left the bad file untouched, and no temporary file behind.
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), text);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `gen-models --check` names a file that differs from what the builder makes, with the key
/// path and both values, exits non-zero and writes nothing; `gen-models` writes the files
/// (and nothing else), after which `--check` passes.
#[test]
fn gen_models_check_names_the_first_difference_and_gen_models_writes_the_files() {
    let dir = temp_dir("gen-models");
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/models");
    for name in extensor_anatomy::models::NAMES {
        std::fs::copy(
            models.join(format!("{name}.json")),
            dir.join(format!("{name}.json")),
        )
        .unwrap();
    }
    let run = |check: bool| {
        let mut cmd = xtask();
        cmd.arg("gen-models").arg("--dir").arg(&dir);
        if check {
            cmd.arg("--check");
        }
        cmd.output().unwrap()
    };
    assert!(run(true).status.success());
    let full = dir.join("full.json");
    let mut v = read_json(&full);
    let y = v["nodes"][12]["local"][1].as_f64().unwrap();
    v["nodes"][12]["local"][1] = (y + 0.01).into();
    let edited = serde_json::to_string_pretty(&v).unwrap() + "\n";
    std::fs::write(&full, &edited).unwrap();
    std::fs::remove_file(dir.join("demo.json")).unwrap();
    let res = run(true);
    assert!(!res.status.success());
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(
        err.contains(&format!(
            "full.json: nodes[12].local[1]: committed {:?}, built {y:?}",
            y + 0.01
        )),
        "stderr: {err}"
    );
    assert!(err.contains("demo.json: missing"), "stderr: {err}");
    assert!(!err.contains("trivial.json"), "stderr: {err}");
    assert!(!err.contains("full_p1.json"), "stderr: {err}");
    assert_eq!(std::fs::read_to_string(&full).unwrap(), edited);
    assert!(!dir.join("demo.json").exists());
    assert!(run(false).status.success());
    assert!(run(true).status.success());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        extensor_anatomy::models::NAMES.len(),
        "no temporary file left"
    );
    assert_eq!(
        std::fs::read_to_string(&full).unwrap(),
        std::fs::read_to_string(models.join("full.json")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `check-models` solves each case and prints one line per case; an unknown model is named.
#[test]
fn check_models_prints_one_line_per_case() {
    let res = xtask()
        .args([
            "check-models",
            "--models",
            "trivial",
            "--postures",
            "extension",
            "--quick",
        ])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let out = String::from_utf8_lossy(&res.stdout);
    let lines: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines.len(), 2, "{out}");
    for (line, load) in lines.iter().zip(["all 2.9", "all 5.9"]) {
        assert!(
            line.starts_with(&format!("trivial  extension    {load}")),
            "{line}"
        );
        assert!(line.contains(" side ok "), "{line}");
    }
    let res = xtask()
        .args(["check-models", "--models", "no_such_model", "--quick"])
        .output()
        .unwrap();
    assert!(!res.status.success());
    assert!(String::from_utf8_lossy(&res.stderr).contains("no_such_model"));
}

#[test]
fn unknown_posture_and_muscle_are_named() {
    let dir = temp_dir("args");
    let res = write_scene("demo", "fist", &["--load", "1"], &dir.join("a.json"));
    assert!(!res.status.success());
    assert!(String::from_utf8_lossy(&res.stderr).contains("unknown posture \"fist\""));
    let res = write_scene(
        "demo",
        "extension",
        &["--muscles", "XYZ=2"],
        &dir.join("b.json"),
    );
    assert!(!res.status.success());
    assert!(String::from_utf8_lossy(&res.stderr).contains("muscle \"XYZ\""));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A command that draws nothing loads no font library: FreeType is compiled in and
/// fontconfig opened by the first figure (linked, they and libpng, zlib and brotli cost every
/// command ~0.7 ms of start-up). The dynamic loader's own log (glibc's `LD_DEBUG=libs`) says
/// what it loaded.
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn commands_that_draw_nothing_load_no_font_library() {
    let out = xtask()
        .arg("--version")
        .env("LD_DEBUG", "libs")
        .output()
        .unwrap();
    assert!(out.status.success());
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains("libc.so"), "the loader's log: {log}");
    for lib in ["libfontconfig", "libfreetype", "libpng"] {
        assert!(!log.contains(lib), "{lib} is loaded at start-up:\n{log}");
    }
}

#[test]
fn draw_writes_an_svg_and_a_png() {
    let dir = temp_dir("draw");
    let res = xtask()
        .args([
            "draw",
            "--model",
            "demo",
            "--posture",
            "extension",
            "--load",
            "2.9",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let svg = std::fs::read_to_string(dir.join("demo_extension.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
    let png = std::fs::read(dir.join("demo_extension.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_model_and_study_posture_scenes_and_solves() {
    let dir = temp_dir("study");
    for model in ["full", "trivial"] {
        for posture in ["extension", "mid-flexion", "flexion"] {
            let scene = dir.join(format!("{model}-{posture}.json"));
            let st = write_scene(model, posture, &["--load", "2.9"], &scene).status;
            assert!(st.success(), "scene {model} {posture}");
            let res = xtask().arg("solve").arg(&scene).output().unwrap();
            assert!(
                res.status.success(),
                "solve {model} {posture}: {}",
                String::from_utf8_lossy(&res.stderr)
            );
            let v = read_json(&scene);
            assert_eq!(v["solution"]["converged"], true);
            assert!(v["solution"]["max_residual"].as_f64().unwrap() < 1e-6);
            // EDC, UI, RI and LU at 2.9 N each: every one of them extends the PIP (positive
            // is flexion), so its torque is an extension, below the 11.6 N they pull with
            // times 10 mm (the dorsal apparatus lies within the finger's half-thickness of
            // the joint's centre).
            let torques = &v["solution"]["joint_torques"];
            let pip = torques["pip_flexion"].as_f64().unwrap();
            assert!(
                pip < 0.0 && pip > -4.0 * 2.9 * 10.0,
                "{model} {posture}: PIP torque {pip} N mm"
            );
            // The fingertip force is the least-squares balance of the written torques: with
            // columns J_k = a_k x (tip - c_k), the torques' misfit J^T f - tau is orthogonal
            // to the columns' span, J (J^T f - tau) = 0 (to rounding of |J| |tau|).
            let vec3 = |x: &serde_json::Value| -> [f64; 3] {
                let a = x.as_array().unwrap();
                [0, 1, 2].map(|i| a[i].as_f64().unwrap())
            };
            let f = vec3(&v["solution"]["fingertip_force"]);
            let tip = vec3(&v["fingertip"]["point"]);
            let mut j_misfit = [0.0; 3];
            let mut scale = 0.0f64;
            for joint in v["joints"].as_array().unwrap() {
                let (c, a) = (vec3(&joint["center"]), vec3(&joint["axis"]));
                let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                let a = a.map(|x| x / norm);
                let r = [tip[0] - c[0], tip[1] - c[1], tip[2] - c[2]];
                let col = [
                    a[1] * r[2] - a[2] * r[1],
                    a[2] * r[0] - a[0] * r[2],
                    a[0] * r[1] - a[1] * r[0],
                ];
                let tau = torques[joint["name"].as_str().unwrap()].as_f64().unwrap();
                let misfit = col[0] * f[0] + col[1] * f[1] + col[2] * f[2] - tau;
                for i in 0..3 {
                    j_misfit[i] += col[i] * misfit;
                }
                scale = scale.max(col.iter().map(|x| x.abs()).sum::<f64>() * tau.abs());
            }
            assert!(
                j_misfit.iter().all(|x| x.abs() < 1e-9 * scale),
                "{model} {posture}: J (J^T f - tau) = {j_misfit:?}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--lesion` changes the network the scene holds and the scene records it (a key that
/// `solve` keeps); a bad spec or an unknown structure is refused naming the option, and
/// nothing is written.
#[test]
fn a_lesioned_scene_records_its_lesions_and_bad_lesions_are_named() {
    let dir = temp_dir("lesion");
    let scene = dir.join("s.json");
    let out = dir.join("solved.json");
    let o = write_scene(
        "full",
        "extension",
        &["--load", "2.9", "--lesion", "rupture:terminal_tendon"],
        &scene,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&scene);
    assert_eq!(v["lesions"]["lesions"][0], "rupture:terminal_tendon@0.5");
    // The cut (mid-drape, between the conjoined bands and the DIP head) leaves the part on
    // the insertion, renamed.
    let strings: Vec<&str> = v["elements"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|e| e["string"].as_str())
        .collect();
    assert!(!strings.contains(&"terminal_tendon"));
    assert!(strings.contains(&"terminal_tendon.distal"));
    let st = xtask()
        .arg("solve")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let v = read_json(&out);
    assert_eq!(v["lesions"]["lesions"][0], "rupture:terminal_tendon@0.5");
    assert_eq!(v["solution"]["joint_torques"]["dip_flexion"], 0.0);
    for (spec, says) in [
        ("rupture:terminal_tendon@1.5", "outside [0, 1]"),
        ("weaken:hood:0.5", "extensor_hood"),
        ("lengthen:terminal_tendon:-2", "must be finite and >= 0"),
    ] {
        let bad = dir.join("bad.json");
        let o = write_scene(
            "full",
            "extension",
            &["--load", "2.9", "--lesion", spec],
            &bad,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !bad.exists(), "{spec}");
        assert!(
            err.contains("--lesion") && err.contains(says),
            "{spec}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `cargo xtask lesion` writes its folder whole (the report file records the lesions,
/// report.md, the lesioned model, the figures); an unknown structure writes nothing.
#[test]
fn the_lesion_report_writes_its_folder_or_nothing() {
    let dir = temp_dir("lesion-report");
    let exp = dir.join("feasible.json");
    std::fs::write(
        &exp,
        r#"{"schema": "extensor-experiment/1", "name": "one posture", "description": "",
            "models": ["full"], "postures": ["extension"], "loads_n": [2.9],
            "muscles": ["EDC", "UI"], "medial": "medial_tendon",
            "terminal": "terminal_tendon", "montecarlo": "montecarlo.json"}"#,
    )
    .unwrap();
    let lesions = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/lesions/mallet.json");
    let out = dir.join("mallet");
    let o = xtask()
        .args(["lesion", "--model", "full", "--width", "500", "--lesions"])
        .arg(&lesions)
        .arg("--experiment")
        .arg(&exp)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out.join("lesion.json"));
    assert_eq!(v["schema"], "extensor-lesion-report/1");
    assert_eq!(v["provenance"]["lesions"][0], "rupture:terminal_tendon@0.5");
    assert_eq!(v["lesions"]["lesions"][0], "rupture:terminal_tendon@0.5");
    assert!(
        v["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|i| i["role"] == "lesions")
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("# Lesion report: mallet") && md.contains("Bendre AA"));
    for f in [
        "lesioned_model.json",
        "figures/feasible_tendon.svg",
        "figures/moment_arms.svg",
        "figures/intact_extension.png",
        "figures/lesioned_extension.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = dir.join("bad");
    let o = xtask()
        .args(["lesion", "--lesion", "rupture:no_such_band", "--experiment"])
        .arg(&exp)
        .arg("--out")
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !bad.exists(), "{err}");
    assert!(
        err.contains("--lesion") && err.contains("no_such_band"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
