//! `idlearn calibrate`: the procedure that fixes the paper's unstated backstepping gains and
//! friction magnitudes on seed 1 (see `harness::calibrate`), printing its search.

use std::path::PathBuf;

use clap::Args;
use harness::procedures::calibrate::{self, CalibrationPlan};
use harness::{ControllerParams, RunRequest, output};

/// Calibrate the paper's setup on seed 1: backstepping's gains (Kp = Kd) on case 2 to the
/// paper's 30 mm, then the friction on case 3 to its 6 mm, for each friction model; print every
/// evaluation and the result, and with --write, the calibrated case files.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Trajectories per evaluation.
    #[arg(long, default_value_t = CalibrationPlan::default().trajectories, value_parser = clap::value_parser!(u64).range(1..), value_name = "N")]
    trajectories: u64,
    /// Seed of the trajectories (1; the benchmark reports seed 0).
    #[arg(long, default_value_t = CalibrationPlan::default().seed)]
    seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, value_name = "N")]
    threads: usize,
    /// Write the calibrated `case1.toml` … `case5.toml` into this folder.
    #[arg(long, value_name = "DIR")]
    write: Option<PathBuf>,
}

pub fn calibrate(request: &RunRequest, args: &CalibrateArgs) -> anyhow::Result<()> {
    let testbed = request.resolve(&[])?;
    let (assets, robot) = (testbed.assets(), testbed.robot());
    if let Some(dir) = &args.write {
        output::prepare_dir(dir)?;
    }
    let plan = CalibrationPlan {
        trajectories: args.trajectories,
        seed: args.seed,
        threads: args.threads,
    };
    println!(
        "calibrating on seed {}, {} trajectories per evaluation (backstepping, mean RMS tool error)",
        plan.seed, plan.trajectories
    );
    let result = calibrate::calibrate(assets, robot, &plan, &mut |e| {
        println!(
            "  {:<34} {:>10.4}: {:>8.3} mm (target {} mm)",
            e.what,
            e.value,
            e.mean * 1e3,
            e.target * 1e3
        );
    })?;
    println!(
        "gains: Kp = Kd = {:?} (case 2: {:.2} mm, paper 30 mm)",
        result.gain,
        result.case_2_mean * 1e3
    );
    for fit in &result.friction {
        match fit.scale {
            Some(s) => println!(
                "friction {}: {s:?} N·m times joint_scale {:?} (case 3: {:.2} mm, paper 6 mm)",
                fit.model.name(),
                robot.file.joint_scale.as_slice(),
                fit.mean * 1e3
            ),
            None => println!(
                "friction {}: not reachable, {:.2} mm already at zero threshold (paper 6 mm)",
                fit.model.name(),
                fit.mean * 1e3
            ),
        }
    }
    let defaults = ControllerParams::default();
    if (defaults.kp, defaults.kd) != (result.gain, result.gain) {
        println!(
            "note: the controllers' default gains are Kp = {}, Kd = {}, not the calibrated ones",
            defaults.kp, defaults.kd
        );
    }
    if let Some(dir) = &args.write {
        for (name, text) in calibrate::case_files(&result)? {
            output::write_atomic(&dir.join(&name), text.as_bytes())?;
        }
        println!("case files written to {}", dir.display());
    }
    Ok(())
}
