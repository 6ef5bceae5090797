//! Where the files a command reads are: the study crate's one rule for every path and its
//! built-in data ([`extensor_study::paths`]).

pub use extensor_study::paths::*;

/// The checkout this binary was built from, for tests that read its committed files.
#[cfg(test)]
pub fn checkout() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}
