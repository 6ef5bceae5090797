//! The binary run from a folder outside the checkout, as a user with a copy of some files
//! would: built-in models and postures need no checkout, a path on the command line is
//! read from the working directory, a path inside a file from that file's folder, and
//! nothing is written in the checkout.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

fn checkout() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A fresh, empty folder outside the checkout.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("extensor-anywhere-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    assert!(
        !d.starts_with(checkout()),
        "the temporary folder is outside the checkout"
    );
    d
}

/// Runs the binary in `dir` with `args`.
fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "should succeed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The error `o` printed, asserting that it failed.
fn failure(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "should fail: {err}");
    err
}

/// Files of the checkout's data, experiments and committed results modified at or after
/// `since`.
fn written_in_checkout(since: SystemTime) -> Vec<PathBuf> {
    fn walk(d: &Path, since: SystemTime, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, since, out);
            } else if e
                .metadata()
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= since)
            {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    for d in ["data", "experiments", "results/golden"] {
        walk(&checkout().join(d), since, &mut out);
    }
    out
}

#[test]
fn an_exported_model_solves_outside_the_checkout_to_the_bits_of_the_built_in_one() {
    let since = SystemTime::now();
    let d = temp_dir("export");
    assert_ok(&run_in(
        &d,
        &["export-model", "full", "--out", "shared.json"],
    ));
    let text = std::fs::read_to_string(d.join("shared.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["skeleton"].is_object(), "the skeleton is inlined");
    for (model, scene) in [
        ("full", "built_in.json"),
        ("shared.json", "shared_scene.json"),
    ] {
        assert_ok(&run_in(
            &d,
            &[
                "scene",
                "--model",
                model,
                "--posture",
                "mid-flexion",
                "--load",
                "2.9",
                "--out",
                scene,
            ],
        ));
        assert_ok(&run_in(&d, &["solve", scene]));
    }
    let a = std::fs::read(d.join("built_in.json")).unwrap();
    let b = std::fs::read(d.join("shared_scene.json")).unwrap();
    assert!(a == b, "the solved scenes differ");
    assert_eq!(written_in_checkout(since), Vec::<PathBuf>::new());
}

#[test]
fn a_copied_experiment_reads_its_data_from_its_own_folder() {
    let since = SystemTime::now();
    let d = temp_dir("identify");
    std::fs::create_dir_all(d.join("experiments/ci")).unwrap();
    std::fs::create_dir_all(d.join("data/strains")).unwrap();
    let mut exp: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(checkout().join("experiments/ci/identify.json")).unwrap(),
    )
    .unwrap();
    exp["swarm"]["particles"] = 4.into();
    exp["swarm"]["iterations"] = 1.into();
    exp["refine"]["enabled"] = false.into();
    std::fs::write(d.join("experiments/ci/identify.json"), exp.to_string()).unwrap();
    std::fs::copy(
        checkout().join("data/strains/synthetic.csv"),
        d.join("data/strains/synthetic.csv"),
    )
    .unwrap();
    let o = run_in(
        &d,
        &[
            "identify",
            "--experiment",
            "experiments/ci/identify.json",
            "--out",
            "out",
        ],
    );
    assert_ok(&o);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/identification.json")).unwrap())
            .unwrap();
    // Recorded relative to the working directory, as from the checkout's root.
    assert_eq!(summary["data"]["path"], "data/strains/synthetic.csv");
    assert_eq!(written_in_checkout(since), Vec::<PathBuf>::new());

    // Moved away from its data, the experiment names its key and the path it resolves to.
    std::fs::create_dir_all(d.join("elsewhere")).unwrap();
    std::fs::write(d.join("elsewhere/identify.json"), exp.to_string()).unwrap();
    let err = failure(&run_in(
        &d,
        &[
            "identify",
            "--experiment",
            "elsewhere/identify.json",
            "--out",
            "out2",
        ],
    ));
    assert!(err.contains("elsewhere/identify.json"), "{err}");
    assert!(err.contains("key `data`"), "{err}");
    assert!(err.contains("../../data/strains/synthetic.csv"), "{err}");
}

#[test]
fn a_file_named_like_a_built_in_does_not_shadow_it() {
    let d = temp_dir("shadow");
    for name in ["full", "extension"] {
        std::fs::write(d.join(name), "not a model").unwrap();
    }
    let scene = |model: &str, out: &str| {
        run_in(
            &d,
            &[
                "scene",
                "--model",
                model,
                "--posture",
                "extension",
                "--load",
                "2.9",
                "--out",
                out,
            ],
        )
    };
    assert_ok(&scene("full", "s.json"));
    assert!(d.join("s.json").exists());
    // A path (with a `/`, or ending in `.json`) is a file, read from the working directory.
    let err = failure(&scene("./full", "t.json"));
    assert!(err.contains("./full"), "{err}");
    let err = failure(&scene("full.json", "t.json"));
    assert!(err.contains("full.json"), "{err}");
    assert!(!d.join("t.json").exists());
}

#[test]
fn a_default_experiment_is_looked_for_in_the_working_directory() {
    let d = temp_dir("default");
    let err = failure(&run_in(&d, &["identify", "--out", "out"]));
    assert!(err.contains("experiments/identify.json"), "{err}");
    assert!(err.contains("working directory"), "{err}");
}

#[test]
fn anova_reads_a_spreadsheet_saved_csv_as_the_plain_one() {
    let d = temp_dir("anova");
    // A 2 x 2 design with two replicates of each cell, the first line a comment.
    let plain = "# made by hand\na,b,y\n1,x,1.0\n1,x,1.5\n1,z,2.0\n1,z,2.75\n\
                 2,x,3.0\n2,x,3.25\n2,z,5.0\n2,z,4.5\n";
    let mut outputs = Vec::new();
    for (folder, text) in [
        ("plain", plain.to_string()),
        (
            "spreadsheet",
            format!("\u{feff}{}", plain.replace('\n', "\r\n")),
        ),
    ] {
        let f = d.join(folder);
        std::fs::create_dir_all(&f).unwrap();
        std::fs::write(f.join("y.csv"), text).unwrap();
        let o = run_in(
            &f,
            &[
                "anova",
                "--input",
                "y.csv",
                "--response",
                "y",
                "--factors",
                "a,b",
            ],
        );
        assert_ok(&o);
        outputs.push(o.stdout);
    }
    assert_eq!(
        String::from_utf8_lossy(&outputs[0]),
        String::from_utf8_lossy(&outputs[1])
    );
}
