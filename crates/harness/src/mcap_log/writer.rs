//! The crash-safe MCAP file: chunked, zstd-compressed, JSON messages with JSON Schemas, written
//! to `<name>.part` and renamed to `<name>` only once its summary section and footer are
//! written, so that a file without `.part` is always a complete, indexed MCAP.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use crate::mcap_log::LogError;

/// `<path>.part`: where a log lives until it is finished.
pub fn part_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".part");
    PathBuf::from(name)
}

/// An MCAP file being written; finished (summary, footer, rename) by [`McapFile::finish`] or,
/// failing that, when dropped.
pub(crate) struct McapFile {
    /// `None` once finished.
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// A reusable serialisation buffer.
    buf: Vec<u8>,
    part_path: PathBuf,
    final_path: PathBuf,
}

impl McapFile {
    /// Creates `<path>.part` and writes the MCAP header.
    pub(crate) fn create(path: &Path) -> Result<McapFile, LogError> {
        let part_path = part_path(path);
        let file = File::create(&part_path).map_err(|source| LogError::Io {
            action: "create",
            path: part_path.clone(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library(concat!("idlearn ", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|source| LogError::Mcap {
                path: part_path.clone(),
                source,
            })?;
        Ok(McapFile {
            writer: Some(writer),
            buf: Vec::with_capacity(4096),
            part_path,
            final_path: path.to_owned(),
        })
    }

    /// The path the finished file will have.
    pub(crate) fn path(&self) -> &Path {
        &self.final_path
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, LogError> {
        self.writer.as_mut().ok_or_else(|| LogError::Io {
            action: "write after finish",
            path: self.final_path.clone(),
            source: std::io::Error::other("log already finished"),
        })
    }

    fn mcap_err(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.part_path.clone(),
            source,
        }
    }

    /// Adds a JSON channel on `topic` with its JSON Schema `(name, schema)`; returns its id.
    pub(crate) fn add_channel(
        &mut self,
        topic: &str,
        (name, schema): (&str, serde_json::Value),
    ) -> Result<u16, LogError> {
        let schema_bytes = serde_json::to_vec(&schema).map_err(|source| LogError::Json {
            topic: "schema",
            source,
        })?;
        let part = self.part_path.clone();
        let mcap_err = |source| LogError::Mcap {
            path: part.clone(),
            source,
        };
        let writer = self.writer()?;
        let schema_id = writer
            .add_schema(name, "jsonschema", &schema_bytes)
            .map_err(mcap_err)?;
        writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(mcap_err)
    }

    /// Writes `msg` as JSON on channel `channel_id`, log and publish time `log_time` (ns).
    pub(crate) fn put<T: Serialize>(
        &mut self,
        channel_id: u16,
        topic: &'static str,
        sequence: u32,
        log_time: u64,
        msg: &T,
    ) -> Result<(), LogError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)
            .map_err(|source| LogError::Json { topic, source })?;
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        let Some(writer) = self.writer.as_mut() else {
            return self.writer().map(|_| ());
        };
        writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| LogError::Mcap {
                path: self.part_path.clone(),
                source,
            })
    }

    /// Writes a metadata record.
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        let record = Metadata {
            name: name.to_owned(),
            metadata,
        };
        let part = self.part_path.clone();
        self.writer()?
            .write_metadata(&record)
            .map_err(|source| LogError::Mcap { path: part, source })
    }

    /// Whether the file is finished.
    pub(crate) fn is_finished(&self) -> bool {
        self.writer.is_none()
    }

    /// Writes the summary section and the footer, flushes, and renames `<name>.part` to
    /// `<name>`; returns the final path. Finishing twice does nothing the second time.
    pub(crate) fn finish(&mut self) -> Result<PathBuf, LogError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(self.final_path.clone());
        };
        writer.finish().map_err(|e| self.mcap_err(e))?;
        let mut out = writer.into_inner();
        out.flush().map_err(|source| LogError::Io {
            action: "flush",
            path: self.part_path.clone(),
            source,
        })?;
        drop(out);
        if let Err(source) = std::fs::rename(&self.part_path, &self.final_path) {
            // a `.part` left behind must mean the process was killed, so an error removes it
            let _ = std::fs::remove_file(&self.part_path);
            return Err(LogError::Io {
                action: "rename to final name",
                path: self.part_path.clone(),
                source,
            });
        }
        Ok(self.final_path.clone())
    }
}

impl Drop for McapFile {
    /// A file dropped unfinished (an early return on error, a panic) is still finished.
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
