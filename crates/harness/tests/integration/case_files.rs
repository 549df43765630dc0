//! Case files, checked value by value.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use controllers::ControllerError;
use dynamics::ArgumentError;
use harness::{Case, CaseError};

#[test]
fn cases_are_checked_value_by_value() {
    let good = include_str!("../../../../assets/cases/harsh/case5.toml");
    let case = Case::from_toml_str(good, "good").unwrap();
    case.check_nq(6).unwrap();
    assert!(matches!(
        case.check_nq(7),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch {
            what,
            expected: 7,
            got: 6
        })) if what == "case friction"
    ));
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        Case::from_toml_str(&good.replacen(from, to, 1), "edited")
    };
    // the principal moments of a rigid body obey the triangle inequality, each one way
    let payload = "[payload]\n";
    for (inertia, accepted) in [
        ("[1.0, 1.0, 1.0]", true),
        ("[2.0, 1.0, 1.0]", true),
        ("[2.1, 1.0, 1.0]", false),
        ("[1.0, 2.1, 1.0]", false),
        ("[1.0, 1.0, 2.1]", false),
        ("[1.0, -1.0, 1.0]", false),
        // sums, not products, bound each moment
        ("[0.6, 0.5, 0.5]", true),
        ("[0.5, 0.6, 0.5]", true),
        ("[0.5, 0.5, 0.6]", true),
    ] {
        let result = edit(payload, &format!("{payload}inertia_diagonal = {inertia}\n"));
        assert_eq!(result.is_ok(), accepted, "{inertia}: {result:?}");
    }
    for (from, to) in [
        ("mass = 0.2  # kg", "mass = -0.2"),
        ("mass = 0.2  # kg", "mass = nan"),
        (payload, "[payload]\ncom_in_tool = [0.0, inf, 0.0]\n"),
        ("friction = [3.0,", "friction = [-3.0,"),
        ("damping = [1.5,", "damping = [nan,"),
    ] {
        assert!(
            matches!(
                edit(from, to),
                Err(CaseError::Invalid { .. }) | Err(CaseError::Malformed { .. })
            ),
            "{to}"
        );
    }
    // friction and damping must be as long as each other
    assert!(matches!(
        edit("damping = [", "damping = [0.5, "),
        Err(CaseError::Invalid { .. })
    ));
}
