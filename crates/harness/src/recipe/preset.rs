//! Presets: a whole recipe under one name, beside the shipped defaults: the robot it is for, its
//! cases, the weights of its learned controllers, the joints its trajectories hold and its
//! controller parameters. `<assets>/presets/paper.toml` is the paper's own recipe as printed
//! ("Combined Online and Offline Inverse Dynamics Learning for a Robot Manipulator", Table I,
//! eqs. 12–13, §IV), with what the paper does not give chosen on seed 1 (`docs/paper-recipe.md`).
//!
//! A preset only supplies defaults: a front end's own options (cases, weights, held joints, a
//! parameter) still win, and a realism profile's parameters come over the preset's.

use std::path::PathBuf;

use serde::Deserialize;

use crate::closed_loop::supervisor::SupervisorSettings;
use crate::error::HarnessError;
use crate::recipe::assets::Assets;
use crate::recipe::case_spec::CaseSpec;
use crate::recipe::param_set::ParamSet;
use crate::recipe::robot::{Robot, TrajectoryFamily};

/// The folder of the presets in an assets folder.
pub(crate) const PRESETS_DIR: &str = "presets";

/// A preset file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// Its name (the file's stem), or the path it was read from.
    #[serde(skip)]
    pub name: String,
    /// What it is, in one line.
    pub description: String,
    /// The robot it is for (a robot file's `name`).
    pub robot: String,
    /// The learned controllers' weights: in the file, relative to the assets folder; loaded by
    /// [`Assets::preset`], that folder's file.
    pub weights: PathBuf,
    /// The cases, as `--cases` names them, in table order.
    pub cases: Vec<String>,
    /// Joints the trajectories hold at their start angle.
    pub hold_joints: Vec<usize>,
    /// Which points the trajectories join, over the robot file's family.
    #[serde(default)]
    pub trajectory_family: Option<TrajectoryFamily>,
    /// Controller parameters over the robot's.
    #[serde(default)]
    pub params: toml::Table,
    /// The supervisor's settings, which turn it on ([`crate::SupervisorSettings`]' fields
    /// over its defaults; an empty table takes them all).
    #[serde(default)]
    pub supervisor: Option<toml::Table>,
    /// Whether the runs end where the arm would make a protective stop.
    #[serde(default)]
    pub protective_stops: Option<bool>,
}

impl Preset {
    /// Parses a preset from TOML text; `name` names it in errors.
    pub fn from_toml_str(text: &str, name: &str) -> Result<Preset, HarnessError> {
        let mut preset: Preset = toml::from_str(text).map_err(|e| HarnessError::PresetFile {
            origin: name.to_owned(),
            message: e.message().to_owned(),
        })?;
        preset.name = name.to_owned();
        preset.params_over(&ParamSet::default())?;
        if let Some(table) = &preset.supervisor {
            SupervisorSettings::default()
                .over_table(table)
                .map_err(|e| HarnessError::PresetFile {
                    origin: name.to_owned(),
                    message: format!("[supervisor]: {e}"),
                })?;
        }
        Ok(preset)
    }

    /// `base` (the robot's parameters) with the preset's over it (its `[params.<controller>]`
    /// tables for one controller).
    pub fn params_over(&self, base: &ParamSet) -> Result<ParamSet, HarnessError> {
        base.over_table(&self.params)
            .map_err(|e| HarnessError::PresetFile {
                origin: self.name.clone(),
                message: format!("[params]: {e}"),
            })
    }

    /// Its cases.
    pub fn case_specs(&self) -> Vec<CaseSpec> {
        self.cases.iter().map(|c| CaseSpec::parse(c)).collect()
    }

    /// Refused unless it is for `robot`.
    pub fn check_robot(&self, robot: &Robot) -> Result<(), HarnessError> {
        if robot.name() != self.robot {
            return Err(HarnessError::PresetFile {
                origin: self.name.clone(),
                message: format!(
                    "it is for the robot `{}`, not `{}`",
                    self.robot,
                    robot.name()
                ),
            });
        }
        Ok(())
    }
}

impl Assets {
    /// The preset `spec`: a name (`paper` is `<assets>/presets/paper.toml`) or a `.toml` path
    /// (whose weights are then relative to `self`). Presets live in an assets folder only.
    pub fn preset(&self, spec: &str) -> Result<Preset, HarnessError> {
        let Some(dir) = self.dir() else {
            return Err(HarnessError::UnknownPreset {
                spec: spec.to_owned(),
                looked_for: "presets are files of an assets folder, and there is none".to_owned(),
                available: "none".to_owned(),
            });
        };
        let path = if spec.ends_with(".toml") {
            PathBuf::from(spec)
        } else {
            dir.join(PRESETS_DIR).join(format!("{spec}.toml"))
        };
        if !path.is_file() {
            return Err(HarnessError::UnknownPreset {
                spec: spec.to_owned(),
                looked_for: format!("no file {}", path.display()),
                available: crate::recipe::assets::toml_stems(&dir.join(PRESETS_DIR)),
            });
        }
        let text = std::fs::read_to_string(&path).map_err(|source| HarnessError::Io {
            path: path.clone(),
            source,
        })?;
        let name = if spec.ends_with(".toml") {
            path.display().to_string()
        } else {
            spec.to_owned()
        };
        let mut preset = Preset::from_toml_str(&text, &name)?;
        preset.weights = dir.join(&preset.weights);
        Ok(preset)
    }
}
