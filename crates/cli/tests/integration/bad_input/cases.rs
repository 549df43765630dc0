//! Cases: unknown names and numbers, and case files with unknown keys or bad values.

use super::*;

type CaseRow = Bad<(&'static str, &'static str), CaseError>;
type UnknownCaseRow = Bad<CaseSpec, HarnessError>;

/// Each row edits `assets/cases/case5.toml` (which has a payload and events) once.
fn case_rows() -> Vec<CaseRow> {
    vec![
        Bad {
            name: "unknown top-level key",
            input: ("controller_knows_payload", "controller_know_payload"),
            variant: variant!(CaseError::Malformed { .. }),
            names: &["unknown field `controller_know_payload`", "edited.toml"],
        },
        Bad {
            name: "unknown payload key",
            input: ("[payload]\n", "[payload]\ncolour = \"red\"\n"),
            variant: variant!(CaseError::Malformed { .. }),
            names: &["unknown field `colour`", "edited.toml"],
        },
        Bad {
            name: "unknown event key",
            input: ("[[events]]\n", "[[events]]\nwhen = 3\n"),
            variant: variant!(CaseError::Malformed { .. }),
            names: &["unknown field `when`", "edited.toml"],
        },
        Bad {
            name: "wrong value type",
            input: ("friction = 0.173", "friction = \"lots\""),
            variant: variant!(CaseError::Malformed { .. }),
            names: &["friction", "edited.toml"],
        },
    ]
}

pub(crate) fn edited_case(dir: &Path, (from, to): (&str, &str)) -> PathBuf {
    let case5 = std::fs::read_to_string(assets_dir().join("cases/case5.toml")).unwrap();
    assert!(case5.contains(from), "edit `{from}` does not apply");
    let path = dir.join("edited.toml");
    std::fs::write(&path, case5.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn unknown_and_malformed_cases_are_typed_errors() {
    let dir = scratch_dir("bad_input_cases");
    expect_rejections(&case_rows(), |&edit| {
        Case::from_file(edited_case(&dir, edit)).map(|_| ())
    });
    let unknown: Vec<UnknownCaseRow> = vec![
        Bad {
            name: "case 6",
            input: CaseSpec::Number(6),
            variant: variant!(HarnessError::UnknownCase { .. }),
            names: &["unknown case `6`", "case6.toml", "available: case1, case2"],
        },
        Bad {
            name: "unknown name",
            input: CaseSpec::Name("nope".into()),
            variant: variant!(HarnessError::UnknownCase { .. }),
            names: &["unknown case `nope`", "nope.toml"],
        },
        Bad {
            name: "missing case file",
            input: CaseSpec::Path("/nonexistent/case9.toml".into()),
            variant: variant!(HarnessError::UnknownCase { .. }),
            names: &["unknown case `/nonexistent/case9.toml`"],
        },
    ];
    for assets in [Assets::locate(None).unwrap(), Assets::Embedded] {
        expect_rejections(&unknown, |spec| assets.case(spec).map(drop));
    }
    let unreadable = Bad {
        name: "unreadable case file",
        input: "/nonexistent/case9.toml",
        variant: variant!(CaseError::Io { .. }),
        names: &["cannot read case file /nonexistent/case9.toml"],
    };
    expect_rejections(&[unreadable], |path| Case::from_file(path).map(drop));
}

#[test]
fn a_case_files_parse_error_is_the_case_files_not_the_controllers() {
    let dir = scratch_dir("bad_input_case_label");
    let path = edited_case(&dir, case_rows()[0].input);
    let assets = Assets::locate(None).unwrap();
    let err = assets.case(&CaseSpec::Path(path.clone())).unwrap_err();
    assert!(
        matches!(err, HarnessError::Case(CaseError::Malformed { .. })),
        "{err:?}"
    );
    let message = err.to_string();
    let label = format!("malformed case file {}: ", path.display());
    assert!(
        message.starts_with(&label),
        "`{message}` is not labelled `{label}`"
    );
}

#[test]
fn unknown_and_malformed_cases_fail_the_cli_naming_them() {
    let mut calls: Vec<BadCall> = case_rows()
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let dir = scratch_dir(&format!("bad_input_case_{i}"));
            let case = edited_case(&dir, row.input);
            BadCall {
                name: row.name,
                args: args(&[
                    "run",
                    "--case",
                    &text(&case),
                    "--controller",
                    "backstepping",
                    "--mcap",
                    &text(&dir.join("run.mcap")),
                ]),
                names: row.names.iter().map(|s| (*s).to_owned()).collect(),
                clean: Some(dir),
            }
        })
        .collect();
    let dir = scratch_dir("bad_input_unknown_case");
    let out = text(&dir.join("results"));
    for (name, spec, named) in [
        ("case number", "9", "case9.toml"),
        ("case name", "case_nine", "case_nine.toml"),
        (
            "case path",
            "/nonexistent/mine.toml",
            "/nonexistent/mine.toml",
        ),
    ] {
        calls.push(BadCall {
            name,
            args: args(&["bench", "--cases", &format!("1,{spec}"), "--out", &out]),
            names: vec![
                format!("unknown case `{spec}`"),
                named.to_owned(),
                "available: case1, case2, case3, case4, case5".to_owned(),
            ],
            clean: Some(dir.clone()),
        });
    }
    expect_cli_rejections(&calls);
}
