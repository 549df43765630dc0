//! Result files: written whole to a temporary name in the target folder, then renamed, so a
//! crash or an interrupt never leaves a partial file under the final name.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

/// Creates `dir` (and its parents) and checks that a file can be written in it, before any
/// long computation starts.
pub fn prepare_dir(dir: &Path) -> anyhow::Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating output folder {}", dir.display()))?;
    let probe = dir.join(".idlearn-write-test");
    fs::write(&probe, b"")
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    fs::remove_file(&probe).with_context(|| format!("cleaning up {}", probe.display()))?;
    Ok(())
}

/// Checks, before any long computation starts, that a file can be written at `path`: its folder
/// is created and writable, and `path` itself is not a folder.
pub fn prepare_file(path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("output file {} is a folder", path.display());
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) => prepare_dir(parent),
        None => prepare_dir(Path::new(".")),
    }
}

/// Writes `bytes` to `path` atomically: `<path>.tmp` first, flushed and synced, then renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = tmp_path(path);
    let result = (|| -> anyhow::Result<()> {
        let mut file =
            fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        file.write_all(bytes)
            .with_context(|| format!("writing {}", tmp.display()))?;
        file.sync_all()
            .with_context(|| format!("syncing {}", tmp.display()))?;
        fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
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
pub fn pretty_json<T: serde::Serialize + ?Sized>(value: &T) -> anyhow::Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec_pretty(value).context("serialising results to JSON")?;
    bytes.push(b'\n');
    Ok(bytes)
}
