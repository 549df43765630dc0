//! How a case is named: by number, by name in the assets folder, by path, or given whole.

use std::fmt;
use std::path::PathBuf;

use crate::recipe::case::Case;

/// A case as a user names it, resolved by [`crate::recipe::assets::Assets::case`].
#[derive(Debug, Clone, PartialEq)]
pub enum CaseSpec {
    /// `N`: the file `cases/caseN.toml` (paper case N for 1 to 5).
    Number(u64),
    /// A name: the file `cases/<name>.toml`.
    Name(String),
    /// A case file anywhere.
    Path(PathBuf),
    /// The case itself (e.g. a Python dict in the case file's form).
    Inline(Box<Case>),
}

impl CaseSpec {
    /// A case named on the command line: digits are a number, a text ending in `.toml` is a
    /// path, anything else a name.
    pub fn parse(text: &str) -> CaseSpec {
        if text.ends_with(".toml") {
            CaseSpec::Path(PathBuf::from(text))
        } else if !text.is_empty() && text.chars().all(|c| c.is_ascii_digit()) {
            text.parse()
                .map_or_else(|_| CaseSpec::Name(text.to_owned()), CaseSpec::Number)
        } else {
            CaseSpec::Name(text.to_owned())
        }
    }

    /// Paper cases 1 to 5 (Table II).
    pub fn paper() -> Vec<CaseSpec> {
        (1..=5).map(CaseSpec::Number).collect()
    }
}

impl fmt::Display for CaseSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CaseSpec::Number(n) => write!(f, "{n}"),
            CaseSpec::Name(name) => f.write_str(name),
            CaseSpec::Path(path) => write!(f, "{}", path.display()),
            CaseSpec::Inline(case) => write!(f, "{} (inline)", case.name),
        }
    }
}

/// A resolved case, the id its trajectories' seeds derive from, and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedCase {
    /// The case.
    pub case: Case,
    /// See [`case_id`].
    pub id: u64,
    /// The file it was read from (or `embedded ...`, `inline`), for messages and log metadata.
    pub origin: String,
}

impl NamedCase {
    /// `case`, its id derived from its name.
    pub fn new(case: Case, origin: String) -> NamedCase {
        NamedCase {
            id: case_id(&case.name),
            case,
            origin,
        }
    }
}

/// The id a case's trajectory and learner seeds derive from: `N` for a case named `caseN` (so
/// an edited copy of `case2.toml` that keeps the name runs the same trajectories), otherwise a
/// hash of the name.
pub fn case_id(name: &str) -> u64 {
    if let Some(n) = name
        .strip_prefix("case")
        .and_then(|n| n.parse::<u64>().ok())
    {
        return n;
    }
    // FNV-1a: stable across platforms and releases, unlike std's hasher
    name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_as_the_command_line_writes_them() {
        assert_eq!(CaseSpec::parse("2"), CaseSpec::Number(2));
        assert_eq!(CaseSpec::parse("case2"), CaseSpec::Name("case2".into()));
        assert_eq!(
            CaseSpec::parse("my/case.toml"),
            CaseSpec::Path(PathBuf::from("my/case.toml"))
        );
        assert_eq!(CaseSpec::parse(""), CaseSpec::Name(String::new()));
        assert_eq!(CaseSpec::parse("2").to_string(), "2");
    }

    #[test]
    fn case_ids_are_the_number_or_a_stable_hash() {
        assert_eq!(case_id("case5"), 5);
        assert_eq!(case_id("mine"), case_id("mine"));
        assert_ne!(case_id("mine"), case_id("yours"));
        // FNV-1a of the empty string is its offset basis
        assert_eq!(case_id(""), 0xcbf2_9ce4_8422_2325);
    }
}
