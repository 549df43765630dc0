//! Parameter files (`--params FILE`): unknown names, values of the wrong type, malformed TOML,
//! values out of range and a missing file.

use harness::ControllerParams;

use super::*;

/// `(file text, words the message must name)`.
const BAD_FILES: [(&str, &str, &[&str]); 4] = [
    (
        "unknown name",
        "learning_rat = 0.001\n",
        &["learning_rat", "learning_rate"],
    ),
    ("wrong type", "window = 2.5\n", &["window"]),
    ("malformed TOML", "learning_rate = \n", &["file"]),
    ("count as text", "draws = \"ten\"\n", &["draws"]),
];

#[test]
fn bad_parameter_files_are_typed_errors_naming_the_file_and_the_key() {
    let dir = scratch_dir("bad_input_params");
    let rows: Vec<Bad<PathBuf, HarnessError>> = BAD_FILES
        .iter()
        .enumerate()
        .map(|(i, (name, text, names))| {
            let path = dir.join(format!("bad{i}.toml"));
            std::fs::write(&path, text).unwrap();
            Bad {
                name,
                input: path,
                variant: variant!(HarnessError::ParameterFile { .. }),
                names,
            }
        })
        .collect();
    expect_rejections(&rows, |path| ControllerParams::read(path).map(drop));
    let missing = Bad {
        name: "missing file",
        input: dir.join("none.toml"),
        variant: variant!(HarnessError::Io { .. }),
        names: &["none.toml"],
    };
    expect_rejections(&[missing], |path| ControllerParams::read(path).map(drop));

    // the binary: exit code 1, the file and the key named, nothing written
    let work = scratch_dir("bad_input_params_cli");
    let out = text(&work.join("results"));
    let mut files: Vec<(String, String, Vec<String>)> = BAD_FILES
        .iter()
        .enumerate()
        .map(|(i, (name, _, names))| {
            let file = text(&dir.join(format!("bad{i}.toml")));
            let mut expected = args(names);
            expected.push(format!("bad{i}.toml"));
            ((*name).to_owned(), file, expected)
        })
        .collect();
    let out_of_range = text(&dir.join("range.toml"));
    std::fs::write(&out_of_range, "learning_rate = -1.0\n").unwrap();
    files.push((
        "out of range".into(),
        out_of_range,
        args(&["learning_rate"]),
    ));
    let calls: Vec<BadCall> = files
        .into_iter()
        .map(|(name, file, names)| BadCall {
            name: Box::leak(name.into_boxed_str()),
            args: quick_bench(&["--params", &file, "--out", &out]),
            names,
            clean: Some(work.clone()),
        })
        .collect();
    expect_cli_rejections(&calls);
}
