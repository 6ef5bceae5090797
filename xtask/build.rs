//! Links the xtask binary as a position-dependent executable, and records the revision of
//! the code it is built from.
//!
//! Linking: as a PIE the binary carries relocations that the loader applies at every start,
//! which cost more than a small scene's whole solve (docs/build.md, "Other build choices").
//! The libraries are unchanged (position independent, as cargo builds them); only the final
//! link differs.
//!
//! Revision: `XTASK_GIT_REVISION` is `git rev-parse HEAD` of the checkout the binary is
//! built in, with `-dirty` when a tracked file differs from it, or `unknown` when it is not
//! built in a git checkout (or git is missing). It is read again whenever what the binary
//! is made of may have changed: the commit (HEAD, its branch, the index) or any file of the
//! workspace's crates, data or experiments, so a binary never claims a revision it was not
//! built from.
use std::path::{Path, PathBuf};
use std::process::Command;

fn git(root: &Path, args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .current_dir(root)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rustc-link-arg-bins=-no-pie");

    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let root = manifest
        .parent()
        .expect("xtask sits in the workspace")
        .to_path_buf();
    for watched in [
        "Cargo.toml",
        "Cargo.lock",
        "crates",
        "xtask/src",
        "xtask/Cargo.toml",
        "data",
        "experiments",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    let revision = match git(&root, &["rev-parse", "HEAD"]) {
        None => "unknown".to_string(),
        Some(head) => {
            // The files a commit or a checkout changes, wherever git keeps them (a worktree's
            // HEAD and index are in its own git folder, the branches in the shared one).
            let mut files = vec![
                "HEAD".to_string(),
                "index".to_string(),
                "packed-refs".to_string(),
            ];
            if let Some(branch) = git(&root, &["symbolic-ref", "-q", "HEAD"]) {
                files.push(branch);
            }
            for f in files {
                if let Some(p) = git(
                    &root,
                    &["rev-parse", "--path-format=absolute", "--git-path", &f],
                ) {
                    println!("cargo:rerun-if-changed={p}");
                }
            }
            let dirty = git(&root, &["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty { format!("{head}-dirty") } else { head }
        }
    };
    println!("cargo:rustc-env=XTASK_GIT_REVISION={revision}");
}
