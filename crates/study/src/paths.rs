//! Where the files a study reads are: one rule for every path, and the data a runner built
//! on this crate carries (`cargo xtask` and the Python package).
//!
//! - **A path on the command line** is relative to the working directory.
//! - **A path inside a file** (an experiment's `data`, `model`, `params`, `truth`, `out`,
//!   `golden`, the other experiment files a study names; a model's `skeleton`) is relative to
//!   the folder of *that file*, so a file and the files it names can be copied elsewhere
//!   together.
//! - **A name with no `/` that does not end in `.json`** is a built-in, never a file: the
//!   models `full`, `trivial`, `full_p1`, `trivial_p1` and `demo`, and the named postures
//!   (`extension`, ...). A file `full` in the working directory does not shadow the built-in
//!   `full`; name it `./full` to read it.
//! - **Built-in data** (the model files data/models/*.json, their skeleton
//!   data/skeleton/middle_finger.json, data/postures.json and the passive moments
//!   data/passive/kamper2002.json) are carried in the binary:
//!   the checkout's files as they were when this crate was built, embedded with `include_str!`
//!   (cargo rebuilds the binary when they change). The binary runs anywhere, a built-in model
//!   is bit for bit the committed file (which `cargo xtask gen-models --check` asserts is
//!   what the anatomy crate builds), and a result records the file's repository path and the
//!   SHA-256 of the very bytes it used, as if it had read the file.
//! - **Default experiment files** (`experiments/identify.json`, ... when `--experiment` is
//!   not given) are looked up in the working directory's `experiments/` folder, not
//!   embedded: they name data files (the strain data, the golden results, each other)
//!   relative to themselves, which an embedded copy could not follow. Run from the checkout's
//!   root, or name the experiment file.
//! - **Results record** a path relative to the working directory when it lies inside it
//!   (`..` resolved lexically), else as given: run from the checkout's root, results name
//!   data/strains/synthetic.csv as they always did.

use std::path::{Component, Path, PathBuf};

use extensor_model::network::Model;

use thiserror::Error;

use crate::files::{FileError, InputFile};

/// Why a model or an input file could not be had.
#[derive(Debug, Error)]
pub enum PathError {
    /// A name that is no built-in model.
    #[error("{0}")]
    Unknown(String),
    /// The model did not load or validate.
    #[error(transparent)]
    Model(#[from] extensor_model::ModelError),
    /// A file could not be read.
    #[error(transparent)]
    File(#[from] FileError),
}

/// Records `path` (which must be readable) in role `role`, shown as results show paths
/// ([`shown`]), with the SHA-256 of its bytes.
pub fn input_file(role: &str, path: &Path) -> Result<InputFile, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(InputFile::of_bytes(role, &shown(path), &bytes))
}

// The built-in data (the models, their skeleton, the named postures, the passive moments)
// are [`crate::builtin`]'s, so that every program built on this crate (the runner, the
// Python package) carries the same bytes.
pub use crate::builtin::{
    BUILT_IN_MODELS, BUILT_IN_PASSIVE, BuiltIn, POSTURES_PATH, POSTURES_TEXT, SKELETON_PATH,
    SKELETON_TEXT, is_name, postures, skeleton,
};

/// A model: built in, or a model file.
#[derive(Debug, Clone)]
pub enum ModelRef {
    /// A model carried in the binary.
    BuiltIn(&'static BuiltIn),
    /// A model file (its skeleton resolved from the file's folder).
    File(PathBuf),
    /// A name that is no built-in model: loading it is an error that lists them.
    Unknown(String),
}

impl ModelRef {
    /// Loads and validates the model.
    pub fn load(&self) -> Result<Model, PathError> {
        match self {
            ModelRef::BuiltIn(b) => Ok(b.load()?),
            ModelRef::File(p) => Ok(Model::load(p)?),
            ModelRef::Unknown(name) => Err(PathError::Unknown(unknown(name))),
        }
    }

    /// The model's file as a result records it in role `role`: its path and SHA-256.
    pub fn input(&self, role: &str) -> Result<InputFile, PathError> {
        match self {
            ModelRef::BuiltIn(b) => Ok(InputFile::of_text(role, b.path, b.text)),
            ModelRef::File(p) => Ok(input_file(role, p)?),
            ModelRef::Unknown(name) => Err(PathError::Unknown(unknown(name))),
        }
    }

    /// The model's skeleton file as a result records it (role `skeleton`), when the model
    /// names one: `None` for a self-contained model (its skeleton is in its file).
    pub fn skeleton_input(&self, model: &Model) -> Result<Option<InputFile>, PathError> {
        use extensor_model::network::SkeletonRef;
        let SkeletonRef::Path(rel) = &model.file.skeleton else {
            return Ok(None);
        };
        Ok(Some(match self {
            ModelRef::BuiltIn(_) => InputFile::of_text("skeleton", SKELETON_PATH, SKELETON_TEXT),
            ModelRef::File(p) => input_file("skeleton", &beside(p, rel))?,
            ModelRef::Unknown(name) => return Err(PathError::Unknown(unknown(name))),
        }))
    }

    /// What messages call the model: its name (built-in) or its path.
    pub fn display(&self) -> String {
        match self {
            ModelRef::BuiltIn(b) => format!("built-in {} ({})", b.name, b.path),
            ModelRef::File(p) => p.display().to_string(),
            ModelRef::Unknown(name) => name.clone(),
        }
    }
}

/// The error of an unknown model name.
fn unknown(name: &str) -> String {
    crate::builtin::unknown_model(name)
}

/// A model named on the command line: a name ([`is_name`]) is a built-in model (an
/// unknown name fails to load, listing them), anything else a path from the working
/// directory.
pub fn model(name_or_path: &str) -> ModelRef {
    if !is_name(name_or_path) {
        return ModelRef::File(PathBuf::from(name_or_path));
    }
    match BUILT_IN_MODELS.iter().find(|b| b.name == name_or_path) {
        Some(b) => ModelRef::BuiltIn(b),
        None => ModelRef::Unknown(name_or_path.to_string()),
    }
}

/// A model that key `key` of `file` (an experiment file) names: a built-in name, else a
/// path from that file's folder, checked to exist ([`named_in`]).
pub fn model_in(file: &Path, key: &str, name_or_path: &str) -> Result<ModelRef, String> {
    match model(name_or_path) {
        ModelRef::File(_) => Ok(ModelRef::File(named_in(file, key, name_or_path)?)),
        ModelRef::Unknown(name) => Err(format!(
            "{}: key `{key}`: {}",
            file.display(),
            unknown(&name)
        )),
        built_in => Ok(built_in),
    }
}

/// The named postures' file as a result records it (role `postures`).
pub fn postures_input() -> InputFile {
    InputFile::of_text("postures", POSTURES_PATH, POSTURES_TEXT)
}

/// The path `relative` names inside `file`: as given when absolute, else from `file`'s
/// folder, with `.` and `..` resolved lexically.
pub fn beside(file: &Path, relative: &str) -> PathBuf {
    let p = Path::new(relative);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    normalize(&file.parent().unwrap_or(Path::new("")).join(p))
}

/// `path` with `.` dropped and each `..` taking back the folder before it, where there is
/// one (lexically: symbolic links are not followed).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// A default experiment file or folder (`experiments/identify.json`, ...), in the working
/// directory.
pub fn default_file(relative: &str) -> PathBuf {
    PathBuf::from(relative)
}

/// Reads a text file without its byte-order mark, with an error that names it (and, for a
/// relative path that is missing, the working directory it was looked for in).
pub fn read_text(path: &Path) -> Result<String, String> {
    extensor_model::files::read_text(path).map_err(|e| {
        let missing = matches!(&e, extensor_model::ModelError::Io { source, .. }
            if source.kind() == std::io::ErrorKind::NotFound);
        match std::env::current_dir() {
            Ok(cwd) if missing && path.is_relative() => {
                format!(
                    "{e} (looked for in the working directory {})",
                    cwd.display()
                )
            }
            _ => e.to_string(),
        }
    })
}

/// The path `key` of experiment file `file` names (relative to the file's folder), checked
/// to exist: an error names the file, the key and the path it resolves to.
pub fn named_in(file: &Path, key: &str, relative: &str) -> Result<PathBuf, String> {
    let p = beside(file, relative);
    match std::fs::metadata(&p) {
        Ok(_) => Ok(p),
        Err(e) => Err(format!(
            "{}: key `{key}`: {relative:?} (relative to the file's folder) is {}, which \
             cannot be read: {e}",
            file.display(),
            p.display()
        )),
    }
}

/// A path as results record it: relative to the working directory when inside it (so that
/// results made in the checkout's root do not depend on where it is checked out), else as
/// given; `.` and `..` resolved lexically either way.
pub fn shown(path: &Path) -> String {
    let cwd = std::env::current_dir().ok();
    let abs = match &cwd {
        Some(d) if path.is_relative() => d.join(path),
        _ => path.to_path_buf(),
    };
    let abs = normalize(&abs);
    match cwd
        .as_deref()
        .and_then(|d| abs.strip_prefix(normalize(d)).ok())
    {
        Some(rel) if !rel.as_os_str().is_empty() => rel.display().to_string(),
        _ => normalize(path).display().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_without_slash_or_json_is_built_in() {
        assert!(matches!(model("full"), ModelRef::BuiltIn(b) if b.name == "full"));
        assert!(matches!(model("full.json"), ModelRef::File(_)));
        assert!(matches!(model("./full"), ModelRef::File(_)));
        assert!(matches!(model("mine"), ModelRef::Unknown(_)));
        assert!(
            model("mine")
                .load()
                .unwrap_err()
                .to_string()
                .contains("full, trivial")
        );
    }

    #[test]
    fn a_path_in_a_file_is_relative_to_its_folder() {
        let exp = Path::new("experiments/ci/identify.json");
        assert_eq!(
            beside(exp, "../../data/strains/synthetic.csv"),
            Path::new("data/strains/synthetic.csv")
        );
        assert_eq!(beside(exp, "/abs/x.csv"), Path::new("/abs/x.csv"));
        assert_eq!(
            beside(Path::new("paper.json"), "identify.json"),
            Path::new("identify.json")
        );
    }
}
