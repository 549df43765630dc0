//! Each controller's parameters: the shared [`ControllerParams`] every controller reads, and
//! per controller the values a layer gives it alone (a profile's `[params.observer]`, a
//! parameter file's `[observer]`), so that tuned gains of one controller leave the others'.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::HarnessError;
use crate::recipe::controller_id::ControllerKind;
use crate::recipe::params::{ControllerParams, with_parameter_file};

/// The parameters of every controller of a run, layer over layer.
///
/// A layer is a table: `name = value` sets a parameter for every controller (and drops it from
/// each controller's own table, since the later layer wins), `controller = { name = value }`
/// sets it for that controller alone. A controller's own table takes only the parameters it
/// reads ([`parameters_read_by`]), so a value that would change nothing is refused by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParamSet {
    shared: ControllerParams,
    /// Each controller's own table, as the layers gave it.
    own: BTreeMap<ControllerKind, toml::Table>,
    /// Each controller's parameters: the shared ones under its own table.
    resolved: BTreeMap<ControllerKind, ControllerParams>,
}

/// What the learned controllers read, in an order whose prefixes are the ablations' lists: the
/// offset alone reads the first five, the frozen nets the first six.
const LEARNED_READS: [&str; 13] = [
    "kp",
    "kd",
    "offset_rate",
    "offset_scale",
    "offset_target",
    "net_input",
    "learning_rate",
    "polyak_c",
    "window",
    "draws",
    "sgd_steps",
    "online_optimizer",
    "online_batch",
];

/// The parameters controller `kind` reads: its gains and what its model and update take.
pub fn parameters_read_by(kind: ControllerKind) -> &'static [&'static str] {
    match kind {
        ControllerKind::Backstepping => &["kp", "kd", "model_armature"],
        ControllerKind::Pid => &["kp", "kd", "ki", "model_armature"],
        ControllerKind::Observer => &["kp", "kd", "observer_gain", "model_armature"],
        ControllerKind::Adaptive => &[
            "kp",
            "kd",
            "adaptation_gain",
            "friction_adaptation_gain",
            "model_armature",
        ],
        ControllerKind::OffsetOnly => &LEARNED_READS[..5],
        ControllerKind::Frozen => &LEARNED_READS[..6],
        ControllerKind::Learned | ControllerKind::Scratch => &LEARNED_READS,
    }
}

impl ParamSet {
    /// `shared` for every controller, none with a table of its own.
    pub fn new(shared: ControllerParams) -> ParamSet {
        ParamSet {
            shared,
            own: BTreeMap::new(),
            resolved: BTreeMap::new(),
        }
    }

    /// The parameters every controller without a table of its own runs with.
    pub fn shared(&self) -> &ControllerParams {
        &self.shared
    }

    /// This set with the layer `table` over it (see [`ParamSet`]); the error names the
    /// parameter (`observer.window`). Types are checked here, ranges by
    /// [`ControllerParams::validate`].
    pub fn over_table(&self, table: &toml::Table) -> Result<ParamSet, HarnessError> {
        let names = ControllerParams::names();
        let is_own = |key: &String, value: &toml::Value| value.is_table() && !names.contains(key);
        let given: toml::Table = table
            .iter()
            .filter(|(key, value)| !is_own(key, value))
            .map(|(key, value)| (key.clone(), value.clone()))
            .collect();
        let shared = self.shared.over_table(&given)?;
        // a layer's shared value wins over a lower layer's own, and its own over its shared
        let mut own = self.own.clone();
        for values in own.values_mut() {
            values.retain(|name, _| !given.contains_key(name));
        }
        for (key, value) in table.iter().filter(|(key, value)| is_own(key, value)) {
            let kind = controller_named(key)?;
            let read = parameters_read_by(kind);
            let values = value.as_table().map_or_else(Default::default, Clone::clone);
            if let Some(bad) = values.keys().find(|n| !read.contains(&n.as_str())) {
                let (name, reads) = (format!("{kind}.{bad}"), read.join(", "));
                return Err(if names.contains(bad) {
                    HarnessError::ParameterNotRead { name, reads }
                } else {
                    HarnessError::UnknownParameter {
                        name,
                        expected: reads,
                    }
                });
            }
            own.entry(kind).or_default().extend(values);
        }
        own.retain(|_, values| !values.is_empty());
        let resolved = own
            .iter()
            .map(|(&kind, values)| {
                shared
                    .over_table(values)
                    .map(|params| (kind, params))
                    .map_err(|e| in_controller(kind, e))
            })
            .collect::<Result<_, _>>()?;
        Ok(ParamSet {
            shared,
            own,
            resolved,
        })
    }

    /// This set with the parameter file at `path` over it: `name = value` lines for every
    /// controller, a `[controller]` table for one; the error names the file.
    pub fn over_file(&self, path: &Path) -> Result<ParamSet, HarnessError> {
        with_parameter_file(path, |table| self.over_table(table))
    }

    /// The parameters controller `kind` runs with: the shared ones under its own table.
    pub fn of(&self, kind: ControllerKind) -> &ControllerParams {
        self.resolved.get(&kind).unwrap_or(&self.shared)
    }

    /// The parameters of each controller with a table of its own, by controller.
    pub fn own(&self) -> &BTreeMap<ControllerKind, ControllerParams> {
        &self.resolved
    }
}

/// The controller a layer's sub-table names; the error lists the parameters and controllers.
fn controller_named(key: &str) -> Result<ControllerKind, HarnessError> {
    key.parse()
        .map_err(|_: HarnessError| HarnessError::UnknownParameter {
            name: key.to_owned(),
            expected: format!(
                "{}, or a controller's table ({})",
                ControllerParams::names().join(", "),
                ControllerKind::ALL.map(ControllerKind::name).join(", ")
            ),
        })
}

/// `error`, a parameter error of controller `kind`'s own table, with the controller in its name.
fn in_controller(kind: ControllerKind, error: HarnessError) -> HarnessError {
    match error {
        HarnessError::InvalidParameter { name, message } => HarnessError::InvalidParameter {
            name: format!("{kind}.{name}"),
            message,
        },
        other => other,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn layer(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    /// The error of the default parameters under the layer `text`.
    fn refused(text: &str) -> HarnessError {
        ParamSet::default().over_table(&layer(text)).unwrap_err()
    }

    #[test]
    fn a_controllers_table_is_its_own_and_the_others_keep_the_shared_values() {
        let set = ParamSet::default()
            .over_table(&layer(
                "kp = 30.0\n[observer]\nkp = 50.0\nobserver_gain = 100\n",
            ))
            .unwrap();
        let observer = set.of(ControllerKind::Observer);
        assert_eq!((observer.kp, observer.observer_gain), (50.0, 100.0));
        assert_eq!(observer.kd, ControllerParams::default().kd);
        for kind in [ControllerKind::Backstepping, ControllerKind::Learned] {
            let p = set.of(kind);
            assert_eq!((p.kp, p.observer_gain), (30.0, 300.0), "{kind}");
        }
        assert_eq!(set.shared().kp, 30.0);
        assert_eq!(
            set.own().keys().copied().collect::<Vec<_>>(),
            [ControllerKind::Observer]
        );
    }

    #[test]
    fn a_later_shared_value_wins_over_an_earlier_controllers_own() {
        let set = ParamSet::default()
            .over_table(&layer("[pid]\nkp = 50.0\nki = 100.0\n"))
            .unwrap()
            .over_table(&layer("kp = 7.0\n"))
            .unwrap();
        let pid = set.of(ControllerKind::Pid);
        assert_eq!((pid.kp, pid.ki), (7.0, 100.0));
        // a later own value wins over an earlier shared one
        let set = set.over_table(&layer("[pid]\nkp = 9.0\n")).unwrap();
        assert_eq!(set.of(ControllerKind::Pid).kp, 9.0);
        assert_eq!(set.of(ControllerKind::Backstepping).kp, 7.0);
        // a table emptied by later shared values is gone
        let set = set.over_table(&layer("kp = 1.0\nki = 2.0\n")).unwrap();
        assert!(set.own().is_empty());
    }

    #[test]
    fn a_table_under_a_parameters_name_is_a_value_of_the_wrong_type() {
        // `[kp]` is the shared `kp` given a table, not a controller's own table
        let err = refused("[kp]\nx = 1\n");
        assert!(
            matches!(&err, HarnessError::InvalidParameter { name, .. } if name == "kp"),
            "{err:?}"
        );
    }

    #[test]
    fn a_parameter_its_controller_does_not_read_is_refused_by_name() {
        let err = refused("[observer]\nwindow = 10\n");
        assert!(
            matches!(&err, HarnessError::ParameterNotRead { name, .. } if name == "observer.window"),
            "{err:?}"
        );
        assert!(err.to_string().contains("kp, kd, observer_gain"), "{err}");
        let err = refused("[observer]\nobserver_gian = 10\n");
        assert!(
            matches!(&err, HarnessError::UnknownParameter { name, .. } if name == "observer.observer_gian"),
            "{err:?}"
        );
        let err = refused("[observers]\nkp = 10\n");
        assert!(
            matches!(&err, HarnessError::UnknownParameter { name, expected }
                if name == "observers" && expected.contains("offset-only")),
            "{err:?}"
        );
        let err = refused("[learned]\nwindow = \"ten\"\n");
        assert!(
            matches!(&err, HarnessError::InvalidParameter { name, .. } if name == "learned.window"),
            "{err:?}"
        );
    }

    #[test]
    fn every_parameter_is_read_by_some_controller_and_each_list_names_real_ones() {
        let names = ControllerParams::names();
        for kind in ControllerKind::ALL {
            for name in parameters_read_by(kind) {
                assert!(names.iter().any(|n| n == name), "{kind}: {name}");
            }
        }
        for name in &names {
            assert!(
                ControllerKind::ALL
                    .into_iter()
                    .any(|k| parameters_read_by(k).contains(&name.as_str())),
                "{name}"
            );
        }
    }
}
