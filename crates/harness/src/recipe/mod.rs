//! Files and arguments → one run request ([`request`]) → a testbed: where the robots, cases, presets,
//! realism profiles and weights come from ([`assets`]), what each file holds ([`robot`],
//! [`case`], [`preset`]), how a user names them ([`case_spec`], [`controller_id`]), the
//! controller parameters ([`params`], each controller's in [`param_set`]), the settings every run of an experiment shares
//! ([`run_options`]), and the testbed a front end runs on ([`testbed`]).

pub mod assets;
pub mod case;
pub mod case_spec;
pub mod controller_id;
pub mod joint_values;
pub mod param_set;
pub mod params;
pub mod path_check;
pub mod preset;
pub mod request;
pub mod robot;
pub mod run_options;
pub mod testbed;
