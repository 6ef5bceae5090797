//! Where the repository's data files are, and how names on the command line map to them.

use std::path::{Path, PathBuf};

/// The repository root (the workspace that holds `data/`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask sits in the workspace")
        .to_path_buf()
}

/// A model given by name (`full` -> data/models/full.json) or by path.
pub fn model(name_or_path: &str) -> PathBuf {
    let p = PathBuf::from(name_or_path);
    if p.exists() || name_or_path.ends_with(".json") || name_or_path.contains('/') {
        p
    } else {
        root()
            .join("data/models")
            .join(format!("{name_or_path}.json"))
    }
}

/// The file of named postures.
pub fn postures() -> PathBuf {
    root().join("data/postures.json")
}

/// A path named in an experiment file: absolute as given, else relative to the repository
/// root.
pub fn in_repo(path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_absolute() { p } else { root().join(p) }
}

/// A default file of the repository (`experiments/identify.json`, ...).
pub fn default_file(relative: &str) -> PathBuf {
    root().join(relative)
}

/// Reads a text file, with an error that names it.
pub fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads an experiment file (schema `extensor-experiment/1`) into `T`, whose schema key
/// `schema` returns: errors name the file and, for malformed JSON or a bad value, the line
/// and column.
pub fn read_experiment<T: serde::de::DeserializeOwned>(
    path: &Path,
    schema: fn(&T) -> &str,
) -> Result<T, String> {
    let exp: T =
        serde_json::from_str(&read_text(path)?).map_err(|e| format!("{}: {e}", path.display()))?;
    if schema(&exp) != "extensor-experiment/1" {
        return Err(format!(
            "{}: key `schema`: expected \"extensor-experiment/1\"",
            path.display()
        ));
    }
    Ok(exp)
}

/// A path as results record it: relative to the repository root when inside it (so that
/// results do not depend on where the repository is checked out), else as given.
pub fn shown(path: &Path) -> String {
    let root = root();
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    };
    match abs.strip_prefix(&root) {
        Ok(rel) => rel.display().to_string(),
        Err(_) => path.display().to_string(),
    }
}
