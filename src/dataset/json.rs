//! JSON reading with the JSON path in every error, and atomic file writing.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::DatasetError;

/// Reads a whole file, naming it in the error.
pub(crate) fn read_bytes(file: &Path) -> Result<Vec<u8>, DatasetError> {
    fs::read(file).map_err(|e| DatasetError::io(file, e))
}

/// Deserialises a whole JSON document. The fast path parses without path tracking; only when
/// it fails is the document parsed again with path tracking, to name the JSON path and
/// line/column in the error.
pub(crate) fn parse_document<'a, T: Deserialize<'a>>(
    file: &Path,
    bytes: &'a [u8],
) -> Result<T, DatasetError> {
    match serde_json::from_slice(bytes) {
        Ok(v) => Ok(v),
        Err(fast_err) => {
            let mut de = serde_json::Deserializer::from_slice(bytes);
            let err = match serde_path_to_error::deserialize::<_, T>(&mut de) {
                Err(e) => {
                    let path = e.path().to_string();
                    DatasetError::Json {
                        file: file.to_path_buf(),
                        path: if path == "." {
                            "(document)".into()
                        } else {
                            path
                        },
                        message: e.into_inner().to_string(),
                    }
                }
                // Parsed with paths but not without: trailing characters after the document.
                Ok(_) => DatasetError::Json {
                    file: file.to_path_buf(),
                    path: "(document)".into(),
                    message: fast_err.to_string(),
                },
            };
            Err(err)
        }
    }
}

/// Deserialises one JSON fragment found at `prefix` inside `file`, with the same fast path.
pub(crate) fn parse_fragment<'a, T: Deserialize<'a>>(
    file: &Path,
    prefix: &str,
    text: &'a str,
) -> Result<T, DatasetError> {
    match serde_json::from_str(text) {
        Ok(v) => Ok(v),
        Err(fast_err) => Err(fragment_error::<T>(file, prefix, text, fast_err)),
    }
}

/// The error of a fragment that failed to parse, with its JSON path.
pub(crate) fn fragment_error<'a, T: Deserialize<'a>>(
    file: &Path,
    prefix: &str,
    text: &'a str,
    fast_err: serde_json::Error,
) -> DatasetError {
    let mut de = serde_json::Deserializer::from_str(text);
    let (path, message) = match serde_path_to_error::deserialize::<_, T>(&mut de) {
        Err(e) => {
            let inner_path = e.path().to_string();
            let path = if inner_path == "." {
                prefix.to_string()
            } else {
                format!("{prefix}.{inner_path}")
            };
            (path, e.into_inner().to_string())
        }
        Ok(_) => (prefix.to_string(), fast_err.to_string()),
    };
    DatasetError::Json {
        file: file.to_path_buf(),
        path,
        message: strip_position(&message),
    }
}

/// serde_json appends " at line L column C"; inside a fragment those numbers would mislead.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over the target, so a crash never leaves half a file. Creates missing parent
/// folders.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DatasetError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    fs::create_dir_all(&dir).map_err(|e| DatasetError::io(&dir, e))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(DatasetError::io(path, e));
    }
    Ok(())
}

/// Serialises `value` as JSON and writes it atomically.
pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), DatasetError> {
    let bytes = serde_json::to_vec(value).map_err(|e| DatasetError::Json {
        file: path.to_path_buf(),
        path: "(document)".into(),
        message: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub").join("a.json");
        write_atomic(&p, b"first version, long").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(p.parent().unwrap()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn fragment_errors_name_the_full_path_without_misleading_positions() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Inner {
            a: Vec<u32>,
        }
        let err =
            parse_fragment::<Inner>(Path::new("f.json"), "annotations[3]", r#"{"a": [1, "x"]}"#)
                .unwrap_err()
                .to_string();
        assert!(err.contains("f.json"), "{err}");
        assert!(err.contains("annotations[3].a[1]"), "{err}");
        assert!(!err.contains("line 1"), "{err}");
    }
}
