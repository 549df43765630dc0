//! Helpers shared by the CLI tests: running the built binary and reading MCAP logs back with
//! the `mcap` crate's reader (independent of the writer's own bookkeeping).

#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built `idlearn` binary.
pub fn idlearn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_idlearn"))
}

/// Runs `idlearn args...` and returns its output.
pub fn run(args: &[&str]) -> Output {
    idlearn().args(args).output().expect("spawning idlearn")
}

/// Runs `idlearn args...`, asserts it succeeded (showing its stderr otherwise) and returns its
/// output.
#[track_caller]
pub fn run_ok(args: &[&str]) -> Output {
    let output = run(args);
    assert_exit_code(&output, 0);
    output
}

/// A finished process's standard error, as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Asserts the process exited with `code`, showing its stderr otherwise.
#[track_caller]
pub fn assert_exit_code(output: &Output, code: i32) {
    assert_eq!(output.status.code(), Some(code), "{}", stderr(output));
}

/// A fresh, empty folder for one test.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One channel's messages, in file order.
#[derive(Debug, Default)]
pub struct Topic {
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema: serde_json::Value,
    pub message_encoding: String,
    pub log_times: Vec<u64>,
    pub sequences: Vec<u32>,
    pub messages: Vec<serde_json::Value>,
}

/// An MCAP log read back.
#[derive(Debug)]
pub struct McapLog {
    pub topics: BTreeMap<String, Topic>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub message_count: u64,
}

/// Reads a finished MCAP: the summary section (which only a finished file has), every message
/// (decoded as JSON) and the metadata records.
pub fn read_mcap(path: &Path) -> McapLog {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .unwrap_or_else(|| panic!("{} has no summary section (not finished)", path.display()));
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let topic = topics.entry(message.channel.topic.clone()).or_default();
        let schema = message
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        topic.schema_name = schema.name.clone();
        topic.schema_encoding = schema.encoding.clone();
        topic.schema = serde_json::from_slice(&schema.data).unwrap();
        topic.message_encoding = message.channel.message_encoding.clone();
        topic.log_times.push(message.log_time);
        topic.sequences.push(message.sequence);
        topic
            .messages
            .push(serde_json::from_slice(&message.data).unwrap());
    }
    let metadata = summary
        .metadata_indexes
        .iter()
        .map(|index| {
            let m = mcap::read::metadata(&bytes, index).unwrap();
            (m.name, m.metadata)
        })
        .collect();
    McapLog {
        topics,
        metadata,
        message_count: summary.stats.expect("statistics record").message_count,
    }
}
