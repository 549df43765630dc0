//! The one error type of the harness.

use std::path::PathBuf;

use crate::mcap_log::LogError;

/// Everything that can go wrong when loading the assets, closing the loop, running a benchmark,
/// collecting data or writing results and logs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HarnessError {
    /// The nominal or plant model could not be built.
    #[error("dynamics: {0}")]
    Dynamics(#[from] dynamics::DynamicsError),
    /// The robot's URDF does not give a usable model.
    #[error("building the robot model from {origin}: {source}")]
    Robot {
        /// The URDF file (or `embedded ...`).
        origin: String,
        /// What is wrong with it.
        source: dynamics::DynamicsError,
    },
    /// The plant refused a command or diverged.
    #[error("plant: {0}")]
    Sim(#[from] sim::SimError),
    /// A controller or a trajectory failed.
    #[error("controller: {0}")]
    Controller(#[from] controllers::ControllerError),
    /// A case could not be read, parsed or validated; the message names the case file (or the
    /// case, when its values are wrong).
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The network bank could not be loaded.
    #[error("neural network: {0}")]
    Nn(#[from] nn::NnError),
    /// An MCAP log could not be written.
    #[error("MCAP log: {0}")]
    Log(#[from] LogError),
    /// A file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A parameter file is not a TOML table of known parameters with values of their types.
    #[error("parameter file {path}: {message}")]
    ParameterFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An output file or folder cannot be used (a folder where a file is to go, ...).
    #[error("output {path}: {reason}")]
    Output {
        /// The path.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// An assets folder given explicitly does not exist.
    #[error(
        "assets folder {path} does not exist (pass the folder with robots/, cases/ and weights/)"
    )]
    AssetsNotFound {
        /// The folder asked for.
        path: PathBuf,
    },
    /// A case named by number or name has no file (or no embedded copy).
    #[error("unknown case `{spec}`: {looked_for} (available: {available})")]
    UnknownCase {
        /// The case as given.
        spec: String,
        /// Where it was looked for.
        looked_for: String,
        /// The cases there are.
        available: String,
    },
    /// A robot named by name has no file (or no embedded copy).
    #[error("unknown robot `{spec}`: {looked_for} (available: {available})")]
    UnknownRobot {
        /// The robot as given.
        spec: String,
        /// Where it was looked for.
        looked_for: String,
        /// The robots there are.
        available: String,
    },
    /// A robot file is not a TOML table of the known fields with values of their types.
    #[error("robot file {origin}: {message}")]
    RobotFile {
        /// The file (or `embedded ...`).
        origin: String,
        /// What is wrong with it.
        message: String,
    },
    /// A realism profile is not a TOML table of the known fields with values in their ranges.
    #[error("realism profile {origin}: {message}")]
    RealismFile {
        /// The file (or the profile's name).
        origin: String,
        /// What is wrong with it.
        message: String,
    },
    /// A realism profile named by name has no file.
    #[error("unknown realism profile `{spec}`: {looked_for} (available: {available})")]
    UnknownRealism {
        /// The profile as given.
        spec: String,
        /// Where it was looked for.
        looked_for: String,
        /// The profiles there are.
        available: String,
    },
    /// A preset file that cannot be used.
    #[error("preset `{origin}`: {message}")]
    PresetFile {
        /// The preset's name or file.
        origin: String,
        /// What is wrong with it.
        message: String,
    },
    /// A preset named by name has no file.
    #[error("unknown preset `{spec}`: {looked_for} (available: {available})")]
    UnknownPreset {
        /// The preset as given.
        spec: String,
        /// Where it was looked for.
        looked_for: String,
        /// The presets there are.
        available: String,
    },
    /// A robot file whose values do not fit its arm.
    #[error("robot `{robot}` ({origin}): {reason}")]
    InvalidRobot {
        /// The robot's name.
        robot: String,
        /// The robot file.
        origin: String,
        /// What is wrong.
        reason: String,
    },
    /// A per-joint list (of a case or a robot file) of the wrong length for the robot.
    #[error(
        "robot `{robot}` has {expected} joints, but {field} gives {got} values (give one value for every joint, or one per joint)"
    )]
    JointCount {
        /// The robot's name.
        robot: String,
        /// The list: the case or robot file and its field.
        field: String,
        /// The robot's joint count.
        expected: usize,
        /// The list's length.
        got: usize,
    },
    /// A learned controller on a robot that ships no weights, with none given.
    #[error(
        "robot `{robot}` ({origin}) ships no weights; train a model (see the README) and pass it as weights"
    )]
    NoWeights {
        /// The robot's name.
        robot: String,
        /// The robot file.
        origin: String,
    },
    /// A dataset file is not the safetensors layout [`crate::procedures::dataset::Dataset`] writes.
    #[error("dataset {path}: {message}")]
    Dataset {
        /// The file (or `"<memory>"`).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A learned controller was asked for, but no network bank was loaded.
    #[error("controller `{controller}` needs a network bank; load one with ClosedLoop::with_bank")]
    NoBank {
        /// The controller asked for.
        controller: &'static str,
    },
    /// An unknown controller name.
    #[error("unknown controller `{name}` (expected one of: {expected})")]
    UnknownController {
        /// The name given.
        name: String,
        /// The valid names.
        expected: String,
    },
    /// A custom controller's name that cannot name it in the result files.
    #[error("invalid controller name `{name}`: {reason}")]
    InvalidControllerName {
        /// The name given.
        name: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A custom controller failed: its factory, or one of its steps, returned an error or a
    /// torque that is not finite. Its run fails; the benchmark goes on.
    #[error("controller `{controller}` {}: {reason}", match step {
        Some(step) => format!("failed at step {step}"),
        None => "could not be built".to_owned(),
    })]
    ControllerFailed {
        /// The controller's name.
        controller: String,
        /// The control step (0-based) it failed at; `None` when its factory failed.
        step: Option<usize>,
        /// What went wrong.
        reason: String,
    },
    /// The arm made a protective stop after a step: a joint beyond its rated speed, or
    /// farther from its desired position than the robot file's following-error limit; the run
    /// ends there.
    #[error("protective stop after step {step}: joint {joint}: {reason}")]
    ProtectiveStop {
        /// The control step (0-based) after which the arm stopped.
        step: usize,
        /// The joint that stopped it.
        joint: String,
        /// What it exceeded.
        reason: String,
    },
    /// A custom plant's factory refused the run's plant: an effect its engine cannot apply, an
    /// engine option it does not know, an engine that is not installed.
    #[error("plant `{plant}`: {message}")]
    InvalidPlant {
        /// The plant's name.
        plant: String,
        /// What its factory said.
        message: String,
    },
    /// A controller parameter that does not exist.
    #[error("unknown controller parameter `{name}` (the parameters are {expected})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The valid names.
        expected: String,
    },
    /// A controller's own parameter table names a parameter that controller does not read.
    #[error("`{name}`: the controller does not read it (it reads {reads})")]
    ParameterNotRead {
        /// `controller.parameter`.
        name: String,
        /// The parameters it reads.
        reads: String,
    },
    /// A controller parameter of the wrong type.
    #[error("controller parameter {name}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: String,
        /// What is wrong with its value.
        message: String,
    },
    /// A supervisor setting that is unknown, of the wrong type or out of its range.
    #[error("supervisor setting {name}: {message}")]
    InvalidSupervisor {
        /// The setting (`supervisor.slew_limit`), or `supervisor` for the whole.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A controller parameter's value written as text (a command-line flag's) that is no value
    /// of its type. The message is the type's own (`invalid float literal`), for a front end
    /// that names the text and where it was given.
    #[error("{message}")]
    UnreadableParameter {
        /// The parameter.
        name: String,
        /// What is wrong with the text.
        message: String,
    },
    /// An episode window that is empty or runs past its trajectory's last step.
    #[error(
        "steps {first}..{end} are no window of a {steps}-step trajectory (give 0 <= first < end <= {steps})"
    )]
    InvalidWindow {
        /// The window's first step.
        first: usize,
        /// One past its last step.
        end: usize,
        /// The trajectory's steps.
        steps: usize,
    },
    /// A case's payload event is scheduled at or past the run's end, so it would never take
    /// effect.
    #[error(
        "the case's payload event at step {step} never takes effect: the run has {steps} steps (0 to {last})",
        last = .steps.saturating_sub(1)
    )]
    EventAfterRun {
        /// The event's step.
        step: usize,
        /// The run's steps.
        steps: usize,
    },
    /// An episode was stepped past its trajectory's last step.
    #[error("the episode is finished: all {steps} steps of its trajectory are taken")]
    EpisodeFinished {
        /// The trajectory's steps.
        steps: usize,
    },
    /// A weights file that could not be read or does not fit the robot.
    #[error("weights {origin}: {source}")]
    Weights {
        /// The file (or `embedded ...`).
        origin: String,
        /// What went wrong.
        source: Box<HarnessError>,
    },
    /// An error in one run, with the run it happened in.
    #[error("{run}: {source}")]
    InRun {
        /// Case, controller and trajectory.
        run: String,
        /// What went wrong.
        source: Box<HarnessError>,
    },
    /// A run that an error stopped, whose steps before the error are in a log (marked failed,
    /// or interrupted if a stop came while it was written).
    #[error("{source}; the steps before it are in `{}`, marked {}", log.display(), ended.name())]
    Logged {
        /// The run's MCAP log.
        log: PathBuf,
        /// How the log ended.
        ended: crate::mcap_log::RunStatus,
        /// What stopped the run.
        source: Box<HarnessError>,
    },
    /// The calibration found no value that reaches its target.
    #[error("calibration: {reason}")]
    Calibration {
        /// What could not be reached.
        reason: String,
    },
    /// A benchmark plan with nothing to run.
    #[error("the benchmark needs at least one {what}")]
    EmptyPlan {
        /// `case`, `controller` or `trajectory`.
        what: &'static str,
    },
    /// A part of a benchmark that does not exist ([`crate::bench::Part`]).
    #[error("part {index} of {count} does not exist: parts are numbered 0 to count - 1")]
    InvalidPart {
        /// The part asked for.
        index: usize,
        /// Into how many parts.
        count: usize,
    },
    /// Reports that are not the parts of one split plan ([`crate::bench::Report::merge`]).
    #[error("the reports are not the parts of one benchmark: {reason}")]
    PartsMismatch {
        /// What does not match.
        reason: String,
    },
    /// The worker threads could not be started.
    #[error("starting the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// Results could not be serialised.
    #[error("serialising {what}: {source}")]
    Serialize {
        /// What was being serialised.
        what: &'static str,
        /// The serialiser's error.
        source: serde_json::Error,
    },
}

/// A case that cannot be used: its file unreadable, not a case, or its values inconsistent.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CaseError {
    /// A case file could not be read.
    #[error("cannot read case file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A case file is not valid TOML or does not follow the case schema.
    #[error("malformed case file {name}: {message}")]
    Malformed {
        /// The file (or what else names the text: `embedded case1.toml`, ...).
        name: String,
        /// The parser's message.
        message: String,
    },
    /// A case is well-formed but inconsistent (negative friction, events out of order, ...).
    #[error("invalid case {name}: {reason}")]
    Invalid {
        /// The case name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

impl HarnessError {
    /// Whether this is a run that ended in the arm's protective stop
    /// ([`HarnessError::ProtectiveStop`]): a result of a benchmark, not a failure of it.
    pub fn is_protective_stop(&self) -> bool {
        match self {
            HarnessError::ProtectiveStop { .. } => true,
            HarnessError::InRun { source, .. } | HarnessError::Logged { source, .. } => {
                source.is_protective_stop()
            }
            _ => false,
        }
    }

    /// Whether this is a run that lost the arm (the plant diverged or the controller's torque
    /// became non-finite): a result of a benchmark, not a failure of it.
    pub fn is_divergence(&self) -> bool {
        match self {
            HarnessError::Sim(
                sim::SimError::Diverged { .. }
                | sim::SimError::Argument(dynamics::ArgumentError::NonFinite { .. }),
            ) => true,
            HarnessError::InRun { source, .. } | HarnessError::Logged { source, .. } => {
                source.is_divergence()
            }
            _ => false,
        }
    }

    /// Whether this is the failure of a run's own part: a custom controller's
    /// ([`HarnessError::ControllerFailed`]) or another engine's step
    /// ([`sim::SimError::EngineFailed`]); the failure of its run, not of a benchmark.
    pub fn is_run_failure(&self) -> bool {
        match self {
            HarnessError::ControllerFailed { .. }
            | HarnessError::Sim(sim::SimError::EngineFailed { .. }) => true,
            HarnessError::InRun { source, .. } | HarnessError::Logged { source, .. } => {
                source.is_run_failure()
            }
            _ => false,
        }
    }
}
