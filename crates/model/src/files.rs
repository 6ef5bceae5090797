//! Reading and writing files: texts whose errors name the file, and writes that never leave
//! a half-written file behind.

use crate::error::ModelError;

/// The text of `path`, with an error that names it.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The temporary file, in `path`'s folder (created if missing), that an atomic write of
/// `path` goes through before its rename: `.NAME.PID.tmp` followed by `suffix` (which keeps
/// an extension a writer needs, e.g. `.png`).
pub fn temporary_for(path: &std::path::Path, suffix: &str) -> std::io::Result<std::path::PathBuf> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    Ok(dir.join(format!(".{name}.{}.tmp{suffix}", std::process::id())))
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// that a failure never leaves a half-written file.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<(), ModelError> {
    use std::io::Write;
    let io = |source| ModelError::Io {
        path: path.display().to_string(),
        source,
    };
    let tmp = temporary_for(path, "").map_err(io)?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
