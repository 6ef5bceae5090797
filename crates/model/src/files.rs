//! Reading and writing files: texts whose errors name the file, and writes that never leave
//! a half-written file behind.

use crate::error::ModelError;

/// The byte-order mark a spreadsheet or editor may put at the start of a UTF-8 file.
pub const BOM: char = '\u{feff}';

/// `text` without a leading byte-order mark (U+FEFF), which editors and spreadsheets may
/// write at the start of a UTF-8 file and which no reader of the project's files expects.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix(BOM).unwrap_or(text)
}

/// `text` without a leading byte-order mark and with its CRLF line endings made LF, as a
/// CSV reader needs it: the `csv` crate counts the lines of CRLF comment lines otherwise
/// than LF ones, which would shift every line number an error or a row names.
pub fn text_lf(text: &str) -> std::borrow::Cow<'_, str> {
    let text = strip_bom(text);
    if text.contains('\r') {
        std::borrow::Cow::Owned(text.replace("\r\n", "\n"))
    } else {
        std::borrow::Cow::Borrowed(text)
    }
}

/// The text of `path` without a leading byte-order mark ([`strip_bom`]), with an error that
/// names the file. Line endings are kept as written (JSON takes `\r\n` as whitespace; a CSV
/// reader makes them LF with [`text_lf`]).
pub fn read_text(path: &std::path::Path) -> Result<String, ModelError> {
    let mut text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.display().to_string(),
        source,
    })?;
    if text.starts_with(BOM) {
        text.drain(..BOM.len_utf8());
    }
    Ok(text)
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
