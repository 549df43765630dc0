//! Where the robot, the test cases and the shipped weights come from: an assets folder (the
//! repository's `assets/` by default, found from where the harness was built, or one the user
//! names), or, when there is no such folder (an installed wheel or binary), the copies compiled
//! into the library. Both front ends resolve everything here, so an edited case file reaches
//! `idlearn bench` and `idlearn.bench()` alike without a rebuild.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use dynamics::Model;
use sha2::{Digest, Sha256};

use crate::HarnessError;
use crate::case_spec::{CaseSpec, NamedCase};

/// The tool frame every metric refers to.
pub const TOOL_FRAME: &str = "tool0";

/// The URDF inside an assets folder.
const URDF_FILE: &str = "ur5/ur5.urdf";
/// The case files' folder inside an assets folder.
const CASES_DIR: &str = "cases";
/// The shipped Table I model inside an assets folder.
const WEIGHTS_FILE: &str = "weights/ur5_table1.safetensors";

/// The repository's files, compiled in for installations without the repository.
mod embedded {
    pub const URDF: &str = include_str!("../../../assets/ur5/ur5.urdf");
    pub const CASES: [(&str, &str); 5] = [
        ("case1", include_str!("../../../assets/cases/case1.toml")),
        ("case2", include_str!("../../../assets/cases/case2.toml")),
        ("case3", include_str!("../../../assets/cases/case3.toml")),
        ("case4", include_str!("../../../assets/cases/case4.toml")),
        ("case5", include_str!("../../../assets/cases/case5.toml")),
    ];
    pub const WEIGHTS: &[u8] = include_bytes!("../../../assets/weights/ur5_table1.safetensors");
}

/// The repository's `assets/` folder, as seen from where this crate was built.
pub fn repository_assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// Where assets are read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Assets {
    /// A folder with `ur5/ur5.urdf`, `cases/*.toml` and `weights/ur5_table1.safetensors`.
    Dir(PathBuf),
    /// The repository's files as they were when the library was built.
    Embedded,
}

/// The robot: its model (tool frame [`TOOL_FRAME`], no payload) and the URDF text it came from.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The rigid-body model.
    pub model: Model,
    /// The URDF text (logged on `/robot_description`).
    pub urdf: String,
    /// Where the URDF came from, for messages.
    pub origin: String,
}

/// A weights file's bytes and where they came from.
#[derive(Debug, Clone)]
pub struct WeightsFile {
    /// The safetensors bytes.
    pub bytes: Cow<'static, [u8]>,
    /// The file, or `embedded ...`.
    pub origin: String,
}

impl WeightsFile {
    /// SHA-256 of the bytes, in lower-case hex.
    pub fn sha256(&self) -> String {
        format!("{:x}", Sha256::digest(&self.bytes))
    }
}

impl Assets {
    /// `dir` if given (it must exist), otherwise the repository's folder if it exists, otherwise
    /// the embedded copies.
    pub fn locate(dir: Option<&Path>) -> Result<Assets, HarnessError> {
        let (dir, explicit) = match dir {
            Some(d) => (d.to_owned(), true),
            None => (repository_assets_dir(), false),
        };
        if !dir.is_dir() {
            return if explicit {
                Err(HarnessError::AssetsNotFound { path: dir })
            } else {
                Ok(Assets::Embedded)
            };
        }
        // a clean absolute path for messages and log metadata (`.../assets`, not `.../cli/../../assets`)
        let dir = dir
            .canonicalize()
            .map_err(|source| HarnessError::Io { path: dir, source })?;
        Ok(Assets::Dir(dir))
    }

    /// The folder, unless embedded.
    pub fn dir(&self) -> Option<&Path> {
        match self {
            Assets::Dir(d) => Some(d),
            Assets::Embedded => None,
        }
    }

    /// The folder's path, or `embedded`.
    pub fn describe(&self) -> String {
        match self {
            Assets::Dir(d) => d.display().to_string(),
            Assets::Embedded => "embedded".to_owned(),
        }
    }

    /// The robot model and its URDF text.
    pub fn robot(&self) -> Result<Robot, HarnessError> {
        let (urdf, origin) = match self {
            Assets::Dir(d) => {
                let path = d.join(URDF_FILE);
                let text = std::fs::read_to_string(&path).map_err(|source| HarnessError::Io {
                    path: path.clone(),
                    source,
                })?;
                (text, path.display().to_string())
            }
            Assets::Embedded => (embedded::URDF.to_owned(), "embedded ur5.urdf".to_owned()),
        };
        let model =
            Model::from_urdf_str(&urdf, TOOL_FRAME).map_err(|source| HarnessError::Robot {
                origin: origin.clone(),
                source,
            })?;
        Ok(Robot {
            model,
            urdf,
            origin,
        })
    }

    /// The weights at `path`, or the shipped Table I model when `None`; an unreadable file is
    /// a [`HarnessError::Weights`] naming it.
    pub fn weights(&self, path: Option<&Path>) -> Result<WeightsFile, HarnessError> {
        let read = |path: PathBuf| {
            let bytes = std::fs::read(&path).map_err(|source| HarnessError::Weights {
                origin: path.display().to_string(),
                source: Box::new(HarnessError::Io {
                    path: path.clone(),
                    source,
                }),
            })?;
            Ok(WeightsFile {
                bytes: Cow::Owned(bytes),
                origin: path.display().to_string(),
            })
        };
        match (path, self) {
            (Some(p), _) => read(p.to_owned()),
            (None, Assets::Dir(d)) => read(d.join(WEIGHTS_FILE)),
            (None, Assets::Embedded) => Ok(WeightsFile {
                bytes: Cow::Borrowed(embedded::WEIGHTS),
                origin: "embedded ur5_table1.safetensors".to_owned(),
            }),
        }
    }

    /// The case `spec` names, with the id its seeds derive from.
    pub fn case(&self, spec: &CaseSpec) -> Result<NamedCase, HarnessError> {
        let name = match spec {
            CaseSpec::Inline(case) => {
                case.validate()?;
                return Ok(NamedCase::new((**case).clone(), "inline".to_owned()));
            }
            CaseSpec::Path(path) => return self.case_file(spec, path),
            CaseSpec::Number(n) => format!("case{n}"),
            CaseSpec::Name(name) => name.clone(),
        };
        match self {
            Assets::Dir(d) => self.case_file(spec, &d.join(CASES_DIR).join(format!("{name}.toml"))),
            Assets::Embedded => {
                let Some((_, text)) = embedded::CASES.iter().find(|(n, _)| *n == name) else {
                    return Err(HarnessError::UnknownCase {
                        spec: spec.to_string(),
                        looked_for: format!("no embedded {name}.toml (and no assets folder)"),
                        available: self.available_cases(),
                    });
                };
                let case = controllers::Case::from_toml_str(text, &name)?;
                Ok(NamedCase::new(case, format!("embedded {name}.toml")))
            }
        }
    }

    fn case_file(&self, spec: &CaseSpec, path: &Path) -> Result<NamedCase, HarnessError> {
        if !path.is_file() {
            return Err(HarnessError::UnknownCase {
                spec: spec.to_string(),
                looked_for: format!("no file {}", path.display()),
                available: self.available_cases(),
            });
        }
        let case = controllers::Case::from_file(path)?;
        Ok(NamedCase::new(case, path.display().to_string()))
    }

    /// The names of the cases there are (`case1, ...`), or `none`.
    pub fn available_cases(&self) -> String {
        let mut names: Vec<String> = match self {
            Assets::Dir(d) => std::fs::read_dir(d.join(CASES_DIR))
                .map(|dir| {
                    dir.filter_map(Result::ok)
                        .filter_map(|e| {
                            let p = e.path();
                            if p.extension()? != "toml" {
                                return None;
                            }
                            Some(p.file_stem()?.to_string_lossy().into_owned())
                        })
                        .collect()
                })
                .unwrap_or_default(),
            Assets::Embedded => embedded::CASES
                .iter()
                .map(|(n, _)| (*n).to_owned())
                .collect(),
        };
        names.sort();
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_files_are_the_repository_files() {
        let dir = Assets::locate(None).unwrap();
        assert!(dir.dir().is_some(), "tests run from the repository");
        let embedded = Assets::Embedded;
        assert_eq!(dir.robot().unwrap().urdf, embedded.robot().unwrap().urdf);
        for n in 1..=5 {
            let spec = CaseSpec::Number(n);
            let (a, b) = (dir.case(&spec).unwrap(), embedded.case(&spec).unwrap());
            assert_eq!((a.case, a.id), (b.case, b.id));
        }
        assert_eq!(
            dir.weights(None).unwrap().sha256(),
            embedded.weights(None).unwrap().sha256()
        );
        assert_eq!(dir.available_cases(), embedded.available_cases());
    }

    #[test]
    fn unknown_cases_name_what_there_is() {
        for assets in [Assets::locate(None).unwrap(), Assets::Embedded] {
            let err = assets.case(&CaseSpec::Number(6)).unwrap_err().to_string();
            assert!(err.starts_with("unknown case `6`"), "{err}");
            assert!(
                err.contains("available: case1, case2, case3, case4, case5"),
                "{err}"
            );
        }
        assert!(matches!(
            Assets::locate(Some(Path::new("/nonexistent/assets"))),
            Err(HarnessError::AssetsNotFound { .. })
        ));
    }
}
