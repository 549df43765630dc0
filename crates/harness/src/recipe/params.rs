//! The controller parameters of a run: one type that the command line's flags, the Python
//! keywords, the result files and the MCAP metadata all take their names, defaults and checks
//! from.

use std::path::Path;

use controllers::{
    AccelerationSignal, AdaptationGains, BacksteppingGains, ComputedTorquePid, LearnedConfig,
    MomentumObserver, OffsetScale, OnlineBatch, OnlineOptimizer, SlotineLi,
};
use serde::{Deserialize, Serialize};

use crate::error::HarnessError;

/// One controller parameter as a front end offers it: the command line builds a flag of each
/// (`--offset-rate <C>`, this help, `[default: 0.15]`) and sets the values given through
/// [`ControllerParams::set`], as parameter files and Python keywords do.
#[derive(Debug, Clone)]
pub struct Parameter {
    /// The field's name, which is also its key in a parameter file and its Python keyword.
    pub name: &'static str,
    /// What it is: the field's documentation, on one line.
    pub help: &'static str,
    /// What its value is called in a usage line (`GAIN`, `N`).
    pub value_name: &'static str,
    /// Its default as text (`0.15`, `2000`, `reference`).
    pub default: String,
    /// Reads a value of the field's type from text, in [`ControllerParams::set`]'s form.
    read: fn(&str) -> Result<toml::Value, String>,
}

impl Parameter {
    /// The value `text` (a command-line flag's) writes, in the form [`ControllerParams::set`]
    /// takes; the error's message is the value type's own (`invalid float literal`).
    pub fn read(&self, text: &str) -> Result<toml::Value, HarnessError> {
        (self.read)(text).map_err(|message| HarnessError::UnreadableParameter {
            name: self.name.to_owned(),
            message,
        })
    }
}

/// `text` read as a `T` (by `FromStr`, as a command line reads it) and written as a parameter
/// table's value (by serde, as [`ControllerParams::to_table`] writes it).
fn read_as<T>(text: &str) -> Result<toml::Value, String>
where
    T: std::str::FromStr + Serialize,
    T::Err: std::fmt::Display,
{
    let value: T = text.parse().map_err(|e: T::Err| e.to_string())?;
    toml::Value::try_from(value).map_err(|e| e.to_string())
}

/// Declares the parameter struct and [`ControllerParams::parameters`] from one list, so that a
/// field's documentation is its help text and each field has its entry.
macro_rules! parameter_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])+
                #[value_name = $value_name:literal]
                pub $field:ident: $ty:ty,
            )+
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                $(#[doc = $doc])+
                pub $field: $ty,
            )+
        }

        impl $name {
            /// Every parameter with its default, in declaration order (that of
            /// [`ControllerParams::names`]).
            pub fn parameters() -> Vec<Parameter> {
                let defaults = $name::default();
                vec![$(
                    Parameter {
                        name: stringify!($field),
                        help: concat!($($doc),+).trim(),
                        value_name: $value_name,
                        default: defaults.$field.to_string(),
                        read: read_as::<$ty>,
                    },
                )+]
            }
        }
    };
}

parameter_table! {
    /// The parameters a user tunes; each default is the documented one of the controllers crate,
    /// so a benchmark with no option reproduces the shipped Table III. The serde names are the
    /// command line's (`offset_rate` is `--offset-rate`) and the Python keywords.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct ControllerParams {
        /// Backstepping's `Kp` (1/s), also the learned controller's outer-loop `Kp`.
        #[value_name = "GAIN"]
        pub kp: f64,
        /// Backstepping's `Kd` (1/s), also the learned controller's outer-loop `Kd`.
        #[value_name = "GAIN"]
        pub kd: f64,
        /// Offset rate `c` of paper eq. 12, `η_i = c · M̂_ii` (0 <= c < 2), or `η_i = c`
        /// (N·m·s²/rad) with `offset_scale` `scalar`.
        #[value_name = "C"]
        pub offset_rate: f64,
        /// How eq. 12's `η` scales per joint: `inertia` (`η_i = c · M̂_ii`, the nominal inertia
        /// at a reference pose) or `scalar` (`η_i = c`, the paper's one scalar).
        #[value_name = "SCALE"]
        pub offset_scale: OffsetScale,
        /// Online SGD learning rate on the standardised torque loss (paper eq. 8).
        #[value_name = "LR"]
        pub learning_rate: f64,
        /// `c` of the stochastic Polyak cap on each net's online SGD rate, `min(learning_rate,
        /// L/(c‖∇L‖²))`; 0 for no cap.
        #[value_name = "C"]
        pub polyak_c: f64,
        /// Samples in the online sliding window.
        #[value_name = "N"]
        pub window: usize,
        /// Samples drawn from the window, besides the newest, per online minibatch.
        #[value_name = "N"]
        pub draws: usize,
        /// Online SGD steps per control step.
        #[value_name = "N"]
        pub sgd_steps: usize,
        /// The acceleration the network reads: `desired` (`qdd_d`, eq. 13 as written) or
        /// `reference` (`qdd_ref`, with the outer loop).
        #[value_name = "INPUT"]
        pub net_input: AccelerationSignal,
        /// The acceleration the offset drives the measured one to: `reference` (`qdd_ref`, with
        /// the outer loop) or `desired` (`qdd_d`, eq. 12 as written).
        #[value_name = "TARGET"]
        pub offset_target: AccelerationSignal,
        /// The optimiser of the online steps: `sgd` (plain SGD with the Polyak cap) or `adam`
        /// (Adam at `learning_rate`, Table I's offline optimiser online; `polyak_c` 0).
        #[value_name = "OPTIMIZER"]
        pub online_optimizer: OnlineOptimizer,
        /// What each online step's minibatch holds: `draws` (the newest sample and `draws`
        /// drawn from the window) or `window` (every sample of the sliding window, once).
        #[value_name = "BATCH"]
        pub online_batch: OnlineBatch,
        /// The PID controller's integral gain `Ki` (1/s³), on top of the `Kp`, `Kd` loop; stable
        /// below `(Kp + Kd)·(Kd·Kp + 1)`.
        #[value_name = "GAIN"]
        pub ki: f64,
        /// The momentum observer's gain `K_O` (1/s), the bandwidth of its disturbance estimate.
        #[value_name = "GAIN"]
        pub observer_gain: f64,
        /// The adaptive controller's payload adaptation gain `γ` (kg·s²/m²).
        #[value_name = "GAIN"]
        pub adaptation_gain: f64,
        /// The adaptive controller's friction adaptation gain `γ_f`.
        #[value_name = "GAIN"]
        pub friction_adaptation_gain: f64,
        /// Whether the model-based controllers' model (backstepping, PID, adaptive, observer)
        /// carries the realism profile's nominal rotor inertia (its `[model] armature`); `false`
        /// gives them the URDF's alone.
        #[value_name = "BOOL"]
        pub model_armature: bool,
    }
}

/// The model-based baselines' own gains, chosen on seed 1 (`docs/baselines.md`).
const DEFAULT_KI: f64 = 2000.0;
const DEFAULT_OBSERVER_GAIN: f64 = 300.0;
const DEFAULT_ADAPTATION_GAIN: f64 = 100.0;
const DEFAULT_FRICTION_ADAPTATION_GAIN: f64 = 30.0;

impl Default for ControllerParams {
    fn default() -> ControllerParams {
        let gains = BacksteppingGains::default();
        let learned = LearnedConfig::default();
        ControllerParams {
            kp: gains.kp,
            kd: gains.kd,
            offset_rate: learned.offset_rate,
            offset_scale: learned.offset_scale,
            learning_rate: learned.learning_rate,
            polyak_c: learned.polyak_c,
            window: learned.window,
            draws: learned.draws,
            sgd_steps: learned.sgd_steps,
            net_input: learned.net_input,
            offset_target: learned.offset_target,
            online_optimizer: learned.online_optimizer,
            online_batch: learned.online_batch,
            ki: DEFAULT_KI,
            observer_gain: DEFAULT_OBSERVER_GAIN,
            adaptation_gain: DEFAULT_ADAPTATION_GAIN,
            friction_adaptation_gain: DEFAULT_FRICTION_ADAPTATION_GAIN,
            model_armature: true,
        }
    }
}

impl ControllerParams {
    /// Backstepping's gains (paper eq. 14), also the learned controller's outer loop.
    pub fn gains(&self) -> BacksteppingGains {
        BacksteppingGains {
            kp: self.kp,
            kd: self.kd,
        }
    }

    /// The learned controller's configuration with these parameters; its seed, thread count
    /// and reference pose are the defaults, set per run by the harness.
    pub fn learned_config(&self) -> LearnedConfig {
        LearnedConfig {
            gains: self.gains(),
            offset_rate: self.offset_rate,
            offset_scale: self.offset_scale,
            learning_rate: self.learning_rate,
            polyak_c: self.polyak_c,
            window: self.window,
            draws: self.draws,
            sgd_steps: self.sgd_steps,
            net_input: self.net_input,
            offset_target: self.offset_target,
            online_optimizer: self.online_optimizer,
            online_batch: self.online_batch,
            ..LearnedConfig::default()
        }
    }

    /// The adaptive controller's gains.
    pub fn adaptation_gains(&self) -> AdaptationGains {
        AdaptationGains {
            payload: self.adaptation_gain,
            friction: self.friction_adaptation_gain,
        }
    }

    /// Checks every range for a model of `nq` joints controlled every `dt` seconds; the error
    /// names the parameter. (`ki`'s stability bound depends on `kp` and `kd`, which the other
    /// controllers may use at any value: the PID controller checks it when it is built.)
    pub fn validate(&self, nq: usize, dt: f64) -> Result<(), HarnessError> {
        // the reference pose is the robot's (RunOptions), not a parameter
        LearnedConfig {
            offset_reference_q: vec![0.0; nq],
            ..self.learned_config()
        }
        .validate(nq)?;
        ComputedTorquePid::check_integral_gain(self.ki)?;
        MomentumObserver::check_parameters(self.gains(), self.observer_gain, dt)?;
        SlotineLi::check_parameters(self.gains(), self.adaptation_gains(), dt)?;
        Ok(())
    }

    /// The parameters as a table, in declaration order (the names are the keys).
    pub fn to_table(&self) -> toml::Table {
        match toml::Value::try_from(self) {
            Ok(toml::Value::Table(table)) => table,
            // a struct of numbers and a unit enum always serialises to a table
            _ => toml::Table::new(),
        }
    }

    /// The parameters as a summary records them: [`ControllerParams::to_table`] without the
    /// parameters of [`ControllerParams::OMITTED_AT_DEFAULT`] at their defaults, so that the
    /// summaries of runs at the defaults keep the form they had before those parameters existed.
    pub fn summary_table(&self) -> toml::Table {
        let mut table = self.to_table();
        let defaults = ControllerParams::default().to_table();
        for name in ControllerParams::OMITTED_AT_DEFAULT {
            if table.get(name) == defaults.get(name) {
                table.remove(name);
            }
        }
        table
    }

    /// The parameters a summary leaves out at their defaults: those added after the first
    /// committed results.
    pub const OMITTED_AT_DEFAULT: [&'static str; 4] = [
        "offset_scale",
        "online_optimizer",
        "online_batch",
        "model_armature",
    ];

    /// The parameter names, in declaration order.
    pub fn names() -> Vec<String> {
        ControllerParams::default()
            .to_table()
            .keys()
            .cloned()
            .collect()
    }

    /// Sets parameter `name` to `value`, converted as a TOML file would be (an integer is a
    /// valid real number, a real number is not a valid count). Only the type is checked here;
    /// the ranges are checked by [`ControllerParams::validate`].
    pub fn set(&mut self, name: &str, value: toml::Value) -> Result<(), HarnessError> {
        *self = self.over_table(&toml::Table::from_iter([(name.to_owned(), value)]))?;
        Ok(())
    }

    /// The parameters of a parameter file's text (`idlearn bench --params FILE`): a TOML table
    /// of `name = value` lines over the defaults. Unknown names and values of the wrong type
    /// are errors; ranges are checked by [`ControllerParams::validate`].
    pub fn from_toml_text(text: &str) -> Result<ControllerParams, HarnessError> {
        ControllerParams::default().over_toml_text(text)
    }

    /// These parameters with the values of a parameter file's text replacing theirs.
    pub fn over_toml_text(&self, text: &str) -> Result<ControllerParams, HarnessError> {
        self.over_table(&parameter_table(text)?)
    }

    /// These parameters with the values of `table` (`name = value`) replacing theirs.
    /// One conversion of the whole table, as [`ControllerParams::set`] converts a value; an
    /// unknown name or a value of the wrong type is an error naming it.
    pub fn over_table(&self, table: &toml::Table) -> Result<ControllerParams, HarnessError> {
        let mut merged = self.to_table();
        for (name, value) in table {
            let slot = merged
                .get_mut(name)
                .ok_or_else(|| HarnessError::UnknownParameter {
                    name: name.clone(),
                    expected: ControllerParams::names().join(", "),
                })?;
            *slot = value.clone();
        }
        toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| {
                // the value that does not convert: the only one, or the first that fails alone
                let mut names = table.iter().map(|(name, _)| name);
                let name = if table.len() == 1 {
                    names.next()
                } else {
                    names.find(|&name| self.clone().set(name, table[name].clone()).is_err())
                };
                HarnessError::InvalidParameter {
                    name: name.map_or_else(|| "file".to_owned(), Clone::clone),
                    message: e.message().to_owned(),
                }
            })
    }

    /// The parameters of the parameter file at `path`; the error names the file.
    pub fn read(path: &Path) -> Result<ControllerParams, HarnessError> {
        ControllerParams::default().over_file(path)
    }

    /// These parameters with the values of the parameter file at `path` replacing theirs; the
    /// error names the file.
    pub fn over_file(&self, path: &Path) -> Result<ControllerParams, HarnessError> {
        with_parameter_file(path, |table| self.over_table(table))
    }

    /// Every parameter as a parameter file's text, in declaration order: what
    /// [`ControllerParams::from_toml_text`] reads back to the same values.
    pub fn to_toml_text(&self) -> String {
        self.to_table().to_string()
    }

    /// The parameters as `(name, value)` text pairs, for metadata records.
    pub fn to_strings(&self) -> Vec<(String, String)> {
        self.to_table()
            .into_iter()
            .map(|(k, v)| {
                // Rust's shortest round-trip form (`10`, `0.002`), as every result file writes
                let text = match v {
                    toml::Value::Float(x) => x.to_string(),
                    toml::Value::Integer(i) => i.to_string(),
                    toml::Value::String(s) => s,
                    other => other.to_string(),
                };
                (k, text)
            })
            .collect()
    }
}

/// The table of a parameter file's text.
fn parameter_table(text: &str) -> Result<toml::Table, HarnessError> {
    text.parse()
        .map_err(|e: toml::de::Error| HarnessError::InvalidParameter {
            name: "file".to_owned(),
            message: e.message().to_owned(),
        })
}

/// What `apply` makes of the table of the parameter file at `path`; any error names the file.
pub(crate) fn with_parameter_file<T>(
    path: &Path,
    apply: impl FnOnce(&toml::Table) -> Result<T, HarnessError>,
) -> Result<T, HarnessError> {
    let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
        path: path.to_owned(),
        source,
    })?;
    parameter_table(&text)
        .and_then(|table| apply(&table))
        .map_err(|e| HarnessError::ParameterFile {
            path: path.to_owned(),
            message: e.to_string(),
        })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_fields_in_order() {
        assert_eq!(
            ControllerParams::names(),
            [
                "kp",
                "kd",
                "offset_rate",
                "offset_scale",
                "learning_rate",
                "polyak_c",
                "window",
                "draws",
                "sgd_steps",
                "net_input",
                "offset_target",
                "online_optimizer",
                "online_batch",
                "ki",
                "observer_gain",
                "adaptation_gain",
                "friction_adaptation_gain",
                "model_armature"
            ]
        );
    }

    #[test]
    fn the_table_has_every_field_in_order_and_its_defaults_read_back() {
        let parameters = ControllerParams::parameters();
        let names: Vec<_> = parameters.iter().map(|p| p.name.to_owned()).collect();
        assert_eq!(names, ControllerParams::names());
        let defaults = ControllerParams::default();
        for p in &parameters {
            assert!(
                p.help.ends_with('.') && !p.help.contains('\n') && !p.help.starts_with(' '),
                "{}: {:?}",
                p.name,
                p.help
            );
            let mut read_back = defaults.clone();
            read_back.set(p.name, p.read(&p.default).unwrap()).unwrap();
            assert_eq!(read_back, defaults, "{}: {}", p.name, p.default);
        }
        let polyak = &parameters[5];
        assert_eq!(
            (polyak.name, polyak.value_name, polyak.default.as_str()),
            ("polyak_c", "C", "0.25")
        );
        assert!(
            polyak.help.contains("`min(learning_rate, L/(c‖∇L‖²))`"),
            "{}",
            polyak.help
        );
    }

    #[test]
    fn a_flag_text_reads_as_its_type_or_says_why_not_in_its_types_words() {
        let parameter = |name: &str| {
            ControllerParams::parameters()
                .into_iter()
                .find(|p| p.name == name)
                .unwrap()
        };
        assert_eq!(parameter("kp").read("7").unwrap(), toml::Value::Float(7.0));
        assert_eq!(
            parameter("window").read("7").unwrap(),
            toml::Value::Integer(7)
        );
        assert_eq!(
            parameter("net_input").read("desired").unwrap(),
            toml::Value::String("desired".into())
        );
        for (name, text, message) in [
            ("kp", "abc", "invalid float literal"),
            ("window", "1.5", "invalid digit found in string"),
            (
                "net_input",
                "foo",
                "`foo` is neither `desired` nor `reference`",
            ),
        ] {
            let err = parameter(name).read(text).unwrap_err();
            assert!(
                matches!(&err, HarnessError::UnreadableParameter { name: n, .. } if n == name),
                "{err:?}"
            );
            assert_eq!(err.to_string(), message);
        }
        // a count no parameter table can hold is refused, not dropped
        assert!(parameter("draws").read(&usize::MAX.to_string()).is_err());
    }

    #[test]
    fn a_parameter_file_reads_back_every_value_and_keeps_the_defaults_it_leaves_out() {
        let p = ControllerParams {
            // not a short decimal: the text must still be exact
            learning_rate: 0.1 + 0.2,
            window: 11,
            net_input: AccelerationSignal::Desired,
            ki: 1234.5,
            ..ControllerParams::default()
        };
        let text = p.to_toml_text();
        assert_eq!(ControllerParams::from_toml_text(&text).unwrap(), p);
        assert!(
            text.lines().count() >= ControllerParams::names().len(),
            "{text}"
        );
        let partial = ControllerParams::from_toml_text("window = 3\n").unwrap();
        assert_eq!(
            partial,
            ControllerParams {
                window: 3,
                ..ControllerParams::default()
            }
        );
        assert_eq!(
            ControllerParams::from_toml_text("").unwrap(),
            ControllerParams::default()
        );
    }

    #[test]
    fn read_takes_a_file_and_names_it_when_it_cannot() {
        let dir = std::env::temp_dir().join(format!("idlearn-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("p.toml");
        std::fs::write(&file, "window = 9\n").unwrap();
        assert_eq!(ControllerParams::read(&file).unwrap().window, 9);
        std::fs::write(&file, "window = \"nine\"\n").unwrap();
        let err = ControllerParams::read(&file).unwrap_err();
        assert!(
            matches!(err, HarnessError::ParameterFile { .. }) && err.to_string().contains("p.toml"),
            "{err}"
        );
        let missing = dir.join("none.toml");
        let err = ControllerParams::read(&missing).unwrap_err();
        assert!(
            matches!(err, HarnessError::Io { ref path, .. } if *path == missing),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn set_converts_like_a_toml_file_and_names_the_parameter() {
        let mut p = ControllerParams::default();
        p.set("kp", toml::Value::Integer(4)).unwrap();
        p.set("net_input", toml::Value::String("desired".into()))
            .unwrap();
        p.set("window", toml::Value::Integer(7)).unwrap();
        assert_eq!(
            (p.kp, p.net_input, p.window),
            (4.0, AccelerationSignal::Desired, 7)
        );
        let before = p.clone();
        for (name, value) in [
            ("kp", toml::Value::String("ten".into())),
            ("draws", toml::Value::Float(1.5)),
            ("window", toml::Value::Integer(-5)),
            ("net_input", toml::Value::String("acceleration".into())),
        ] {
            let err = p.set(name, value).unwrap_err();
            assert!(
                matches!(&err, HarnessError::InvalidParameter { name: n, .. } if n == name),
                "{err}"
            );
            assert_eq!(p, before, "a refused value changes nothing");
        }
        assert!(matches!(
            p.set("kpp", toml::Value::Float(1.0)),
            Err(HarnessError::UnknownParameter { .. })
        ));
        // a table: every value in one conversion, the one of the wrong type named among others
        let table = |text: &str| text.parse::<toml::Table>().unwrap();
        let over = before.over_table(&table("kd = 3\nwindow = 9")).unwrap();
        assert_eq!((over.kp, over.kd, over.window), (4.0, 3.0, 9));
        for bad in ["draws = 1.5\nkd = 3", "kd = 3\ndraws = 1.5\nwindow = 9"] {
            let err = before.over_table(&table(bad)).unwrap_err();
            assert!(
                matches!(&err, HarnessError::InvalidParameter { name, .. } if name == "draws"),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn a_non_finite_gain_passes_the_type_check_and_fails_validation() {
        let mut p = ControllerParams::default();
        p.set("kp", toml::Value::Float(f64::NAN)).unwrap();
        assert!(p.validate(6, 1e-3).is_err());
        assert!(ControllerParams::default().validate(6, 1e-3).is_ok());
        // the reference pose is the validated arm's, of any joint count (the Panda's 7)
        assert!(ControllerParams::default().validate(7, 1e-3).is_ok());
    }

    #[test]
    fn the_baselines_gains_are_validated_with_the_control_period() {
        let dt = 1e-3;
        for (name, value) in [
            ("ki", -1.0),
            ("ki", f64::INFINITY),
            ("observer_gain", 1.5 / dt),
            ("adaptation_gain", f64::NAN),
            ("friction_adaptation_gain", -2.0),
        ] {
            let mut p = ControllerParams::default();
            p.set(name, toml::Value::Float(value)).unwrap();
            let err = p.validate(6, dt).unwrap_err();
            assert!(err.to_string().contains(name), "{name}: {err}");
        }
        // the observer bound depends on the period: 1.5/dt passes at half the period
        let p = ControllerParams {
            observer_gain: 1.5 / dt,
            ..ControllerParams::default()
        };
        p.validate(6, dt / 2.0).unwrap();
        assert_eq!(
            p.adaptation_gains(),
            AdaptationGains {
                payload: p.adaptation_gain,
                friction: p.friction_adaptation_gain
            }
        );
    }

    #[test]
    fn a_summary_leaves_out_the_later_parameters_at_their_defaults_and_the_table_keeps_them() {
        let defaults = ControllerParams::default();
        for (name, default, other) in [
            ("offset_scale", "inertia", "scalar"),
            ("online_optimizer", "sgd", "adam"),
            ("online_batch", "draws", "window"),
        ] {
            assert!(ControllerParams::OMITTED_AT_DEFAULT.contains(&name));
            assert!(!defaults.summary_table().contains_key(name), "{name}");
            assert_eq!(defaults.to_table()[name].as_str(), Some(default), "{name}");
            let mut changed = defaults.clone();
            changed
                .set(name, toml::Value::String(other.to_owned()))
                .unwrap();
            assert_eq!(
                changed.summary_table()[name].as_str(),
                Some(other),
                "{name}"
            );
            assert_eq!(changed.to_table()[name].as_str(), Some(other), "{name}");
            let keys: Vec<String> = changed.to_table().keys().cloned().collect();
            assert_eq!(keys, ControllerParams::names());
        }
        let mut scalar = defaults.clone();
        scalar
            .set("offset_scale", toml::Value::String("scalar".to_owned()))
            .unwrap();
        assert_eq!(scalar.learned_config().offset_scale, OffsetScale::Scalar);
        // a summary without them reads back as the defaults
        let back: ControllerParams = toml::Value::Table(defaults.summary_table())
            .try_into()
            .unwrap();
        assert_eq!(back, defaults);
    }

    #[test]
    fn the_learned_config_carries_every_parameter() {
        let p = ControllerParams {
            kp: 1.0,
            kd: 2.0,
            offset_rate: 0.3,
            offset_scale: OffsetScale::Scalar,
            learning_rate: 7e-4,
            polyak_c: 0.5,
            window: 5,
            draws: 6,
            sgd_steps: 7,
            net_input: AccelerationSignal::Desired,
            offset_target: AccelerationSignal::Desired,
            online_optimizer: OnlineOptimizer::Adam,
            online_batch: OnlineBatch::Window,
            ..ControllerParams::default()
        };
        let c = p.learned_config();
        assert_eq!(c.gains, p.gains());
        assert_eq!(
            (c.online_optimizer, c.online_batch, c.offset_scale),
            (
                OnlineOptimizer::Adam,
                OnlineBatch::Window,
                OffsetScale::Scalar
            )
        );
        // every value differs from the controller's own default, so none is left at it
        assert_eq!((c.polyak_c, c.learning_rate), (0.5, 7e-4));
        assert_eq!(
            (
                c.offset_rate,
                c.learning_rate,
                c.window,
                c.draws,
                c.sgd_steps,
                c.net_input,
                c.offset_target
            ),
            (
                0.3,
                7e-4,
                5,
                6,
                7,
                AccelerationSignal::Desired,
                AccelerationSignal::Desired
            )
        );
    }
}
