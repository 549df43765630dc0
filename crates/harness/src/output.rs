//! Result files: written whole to a temporary name in the target folder, then renamed, so a
//! crash or an interrupt never leaves a partial file under the final name; and the checks that
//! an output path is usable, made before any long computation starts.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::HarnessError;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> HarnessError + '_ {
    move |source| HarnessError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Creates `dir` (and its parents) and checks that a file can be written in it.
pub fn prepare_dir(dir: &Path) -> Result<(), HarnessError> {
    fs::create_dir_all(dir).map_err(io(dir))?;
    // one probe a process: processes that share the folder (bench's workers) do not race
    let probe = dir.join(format!(".idlearn-write-test-{}", std::process::id()));
    fs::write(&probe, b"").map_err(io(dir))?;
    fs::remove_file(&probe).map_err(io(&probe))
}

/// Checks that a file can be written at `path`: its folder is created and writable, and `path`
/// itself is not a folder.
pub fn prepare_file(path: &Path) -> Result<(), HarnessError> {
    if path.is_dir() {
        return Err(HarnessError::Output {
            path: path.to_owned(),
            reason: "is a folder, not a file".to_owned(),
        });
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) => prepare_dir(parent),
        None => prepare_dir(Path::new(".")),
    }
}

/// Writes `bytes` to `path` atomically: `<path>.tmp` first, flushed and synced, then renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), HarnessError> {
    let tmp = tmp_path(path);
    let result = (|| {
        let mut file = fs::File::create(&tmp).map_err(io(&tmp))?;
        file.write_all(bytes).map_err(io(&tmp))?;
        file.sync_all().map_err(io(&tmp))?;
        fs::rename(&tmp, path).map_err(io(path))
    })();
    if result.is_err() {
        // best effort: the error being returned matters more than a leftover temporary file
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".tmp");
    PathBuf::from(name)
}

/// `value` as pretty-printed JSON with a final newline.
pub fn pretty_json<T: serde::Serialize + ?Sized>(
    value: &T,
    what: &'static str,
) -> Result<Vec<u8>, HarnessError> {
    let mut bytes = serde_json::to_vec_pretty(value)
        .map_err(|source| HarnessError::Serialize { what, source })?;
    bytes.push(b'\n');
    Ok(bytes)
}
