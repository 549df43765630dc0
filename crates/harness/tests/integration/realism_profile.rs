//! A realism profile as a file and an option: the ideal profile is named `ideal`, a profile's
//! `[params]` come over the robot's, and bad values, bad parameters and per-joint lists of the
//! wrong length are refused, naming the field, before anything runs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use harness::JointValues;
use harness::realism::{Effect, PlantError};
use harness::{ClosedLoop, ControllerKind, HarnessError, ParamSet, Realism, RunOptions};

use crate::common;

#[test]
fn the_ideal_profile_is_named_ideal() {
    assert_eq!(Realism::ideal().name, "ideal");
    assert_eq!(common::assets().realism("ideal").unwrap(), Realism::ideal());
}

#[test]
fn a_profiles_parameters_come_over_the_robots() {
    let robot = common::ur5();
    let ur5 = common::assets().realism("ur5").unwrap();
    // the file's own table, read apart from the profile's parser
    let path = harness::repository_assets_dir().join("realism/ur5.toml");
    let file: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let table = file["params"].as_table().unwrap();
    assert!(!table.is_empty());
    let params = ur5
        .params_over(&ParamSet::new(robot.params().clone()))
        .unwrap();
    let robots = robot.params().to_table();
    for kind in ControllerKind::ALL {
        let mine = params.of(kind).to_table();
        let own = table.get(kind.name()).and_then(toml::Value::as_table);
        for (name, value) in &mine {
            // the controller's own table, else the profile's shared line, else the robot's
            let expected = own
                .and_then(|t| t.get(name))
                .or_else(|| table.get(name).filter(|v| !v.is_table()))
                .unwrap_or(&robots[name]);
            let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
            match (number(expected), number(value)) {
                (Some(a), Some(b)) => assert_eq!(a, b, "{kind}.{name}"),
                _ => assert_eq!(expected, value, "{kind}.{name}"),
            }
        }
    }
    assert_ne!(
        params.of(ControllerKind::Learned),
        robot.params(),
        "the profile changes the learned controller's parameters"
    );
}

fn refused(result: Result<Realism, HarnessError>) -> String {
    match result {
        Err(e @ HarnessError::RealismFile { .. }) => e.to_string(),
        other => panic!("expected a refused profile, got {other:?}"),
    }
}

#[test]
fn a_profile_with_a_bad_value_or_parameter_is_refused_naming_it() {
    for (text, field) in [
        ("[plant]\nmass = -0.1\n", "plant.mass"),
        ("[plant]\nviscous = [1.0, -1.0]\n", "plant.viscous"),
        ("[plant]\nstribeck_static = nan\n", "plant.stribeck_static"),
        (
            "[plant]\nstribeck_velocity = 0.0\n",
            "plant.stribeck_velocity",
        ),
        (
            "[sensors]\nvelocity_noise = nan\n",
            "sensors.velocity_noise",
        ),
        (
            "[sensors]\nacceleration_cutoff = -20.0\n",
            "sensors.acceleration_cutoff",
        ),
        (
            "[actuators]\ntime_constant = inf\n",
            "actuators.time_constant",
        ),
        (
            "[actuators]\ntorque_noise = [0.1, -1.0]\n",
            "actuators.torque_noise",
        ),
        ("[params]\noffset_rte = 0.1\n", "[params]: "),
        // the period must be finite and above zero: each bound alone
        ("control_period = 0.0\n", "control_period"),
        ("control_period = -0.002\n", "control_period"),
        ("control_period = inf\n", "control_period"),
        ("[model]\narmature = [0.1, -0.1]\n", "model.armature"),
        ("[model]\narmature = inf\n", "model.armature"),
    ] {
        let err = refused(Realism::from_toml_str(text, "bad.toml"));
        assert!(err.contains("bad.toml") && err.contains(field), "{err}");
    }
}

#[test]
fn a_profile_with_any_one_effect_is_not_ideal_and_keeps_its_model_when_written() {
    let ur5e = common::assets().realism("ur5e").unwrap();
    assert!(!ur5e.is_ideal() && Realism::ideal().is_ideal());
    for effect in Effect::ALL {
        assert!(!ur5e.only(effect).is_ideal(), "{}", effect.name());
    }
    // the model's armature is written where the profile gives one, and only there
    assert!(ur5e.model.armature.is_some());
    let written = toml::to_string(&ur5e).unwrap();
    assert_eq!(
        Realism::from_toml_str(&written, "written.toml").unwrap(),
        ur5e
    );
    let table: toml::Table = written.parse().unwrap();
    assert!(table.contains_key("model"));
    let ideal: toml::Table = toml::to_string(&Realism::ideal()).unwrap().parse().unwrap();
    assert!(!ideal.contains_key("model"), "{ideal:?}");
}

/// A harness on the UR5 with `plant` as the profile's plant.
fn harness_with(plant: PlantError) -> Result<ClosedLoop, HarnessError> {
    let realism = Realism {
        name: "built".to_owned(),
        plant,
        ..Realism::ideal()
    };
    let options = RunOptions {
        realism,
        ..RunOptions::default()
    };
    ClosedLoop::new(common::ur5().model, options)
}

#[test]
fn a_harness_refuses_a_profile_built_with_a_bad_value_or_list() {
    // values that no file could pass: the harness checks them again
    let err = harness_with(PlantError {
        com: -0.01,
        ..PlantError::default()
    })
    .unwrap_err();
    assert!(
        matches!(&err, HarnessError::RealismFile { origin, message }
            if origin == "built" && message.contains("plant.com")),
        "{err}"
    );
    let err = harness_with(PlantError {
        armature: JointValues::PerJoint(vec![0.1; 5]),
        ..PlantError::default()
    })
    .unwrap_err();
    match err {
        HarnessError::JointCount {
            field,
            expected: 6,
            got: 5,
            ..
        } => assert!(field.contains("`built`'s plant.armature"), "{field}"),
        other => panic!("expected a joint count error, got {other:?}"),
    }
    assert!(
        harness_with(PlantError {
            armature: JointValues::PerJoint(vec![0.1; 6]),
            ..PlantError::default()
        })
        .is_ok()
    );
}
