//! The controller parameters of `bench` and `run`: a parameter file, and a flag per parameter
//! of the harness's table ([`ControllerParams::parameters`]), built at run time.

use std::path::PathBuf;

use clap::parser::ValueSource;
use clap::{Arg, ArgAction, ArgMatches, Args, Command, FromArgMatches};
use harness::{ControllerParams, Parameter};

/// The controller parameters of `bench` and `run`: a parameter file, and a flag per parameter.
#[derive(Debug, Args)]
pub(super) struct ParamArgs {
    /// A parameter file (TOML, `name = value` per line, as `idlearn.sweep` writes its best
    /// configuration): its values replace the robot's (the defaults under its file's
    /// `[params]`), and a parameter flag given on the command line replaces the file's value.
    #[arg(long = "params", value_name = "FILE")]
    file: Option<PathBuf>,
    #[command(flatten)]
    flags: ParamFlags,
}

impl ParamArgs {
    /// The parameter file and the flags given on the command line, by parameter name: what
    /// the run request layers over the robot's, the preset's and the realism profile's.
    pub(super) fn given(&self) -> (Option<PathBuf>, toml::Table) {
        (self.file.clone(), self.flags.0.clone())
    }
}

/// The values of the parameter flags given on the command line, by parameter name.
#[derive(Debug)]
struct ParamFlags(toml::Table);

/// `--offset-rate <C>` for `offset_rate`: its help (without the final period, as clap's derive
/// writes a doc comment) and its default, its value read as the parameter's type.
fn flag(parameter: Parameter) -> Arg {
    let help = parameter.help.strip_suffix('.').unwrap_or(parameter.help);
    Arg::new(parameter.name)
        .long(parameter.name.replace('_', "-"))
        .value_name(parameter.value_name)
        .help(help)
        .default_value(parameter.default.clone())
        .action(ArgAction::Set)
        .value_parser(move |text: &str| parameter.read(text))
}

impl Args for ParamFlags {
    fn augment_args(cmd: Command) -> Command {
        ControllerParams::parameters()
            .into_iter()
            .fold(cmd, |cmd, parameter| cmd.arg(flag(parameter)))
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        ParamFlags::augment_args(cmd)
    }
}

impl FromArgMatches for ParamFlags {
    fn from_arg_matches(matches: &ArgMatches) -> Result<ParamFlags, clap::Error> {
        let given = ControllerParams::parameters()
            .into_iter()
            .filter(|p| matches.value_source(p.name) == Some(ValueSource::CommandLine))
            .filter_map(|p| {
                let value = matches.get_one::<toml::Value>(p.name)?;
                Some((p.name.to_owned(), value.clone()))
            })
            .collect();
        Ok(ParamFlags(given))
    }

    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        *self = ParamFlags::from_arg_matches(matches)?;
        Ok(())
    }
}
