//! The controller parameters `bench` and `run` take on the command line.

use clap::Args;
use controllers::{BacksteppingGains, LearnedConfig, NetInput};
use idlearn_cli::harness::RunOptions;
use serde::Serialize;

/// Controller parameters; each default is the documented one of the controllers crate, so
/// `idlearn bench` with no option reproduces the shipped Table III.
#[derive(Debug, Clone, Args, Serialize)]
pub struct TuningArgs {
    /// Backstepping's `Kp` (1/s), also the learned controller's outer-loop `Kp`.
    #[arg(long, default_value_t = BacksteppingGains::default().kp, value_name = "GAIN")]
    kp: f64,
    /// Backstepping's `Kd` (1/s), also the learned controller's outer-loop `Kd`.
    #[arg(long, default_value_t = BacksteppingGains::default().kd, value_name = "GAIN")]
    kd: f64,
    /// Offset rate `c` of paper eq. 12, `η_i = c · M̂_ii` (0 <= c < 2).
    #[arg(long, default_value_t = LearnedConfig::default().offset_rate, value_name = "C")]
    offset_rate: f64,
    /// Online SGD learning rate on the standardised torque loss (paper eq. 8).
    #[arg(long, default_value_t = LearnedConfig::default().learning_rate, value_name = "LR")]
    learning_rate: f64,
    /// Samples in the online sliding window.
    #[arg(long, default_value_t = LearnedConfig::default().window, value_name = "N")]
    window: usize,
    /// Samples drawn from the window, besides the newest, per online minibatch.
    #[arg(long, default_value_t = LearnedConfig::default().draws, value_name = "N")]
    draws: usize,
    /// Online SGD steps per control step.
    #[arg(long, default_value_t = LearnedConfig::default().sgd_steps, value_name = "N")]
    sgd_steps: usize,
    /// The acceleration the network reads: `desired` (`qdd_d`, eq. 13 as written) or
    /// `reference` (`qdd_ref`, with the outer loop).
    #[arg(long, default_value_t = LearnedConfig::default().net_input, value_parser = parse_net_input, value_name = "INPUT")]
    #[serde(serialize_with = "serialize_net_input")]
    net_input: NetInput,
}

fn parse_net_input(name: &str) -> Result<NetInput, String> {
    NetInput::from_name(name)
        .ok_or_else(|| format!("`{name}` is neither `desired` nor `reference`"))
}

fn serialize_net_input<S: serde::Serializer>(input: &NetInput, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(input.name())
}

impl TuningArgs {
    /// The run options with these parameters and every other option at its default.
    pub fn run_options(&self) -> RunOptions {
        let gains = BacksteppingGains {
            kp: self.kp,
            kd: self.kd,
        };
        RunOptions {
            gains,
            learned: LearnedConfig {
                gains,
                offset_rate: self.offset_rate,
                learning_rate: self.learning_rate,
                window: self.window,
                draws: self.draws,
                sgd_steps: self.sgd_steps,
                net_input: self.net_input,
                ..LearnedConfig::default()
            },
            ..RunOptions::default()
        }
    }
}
