//! Writes, for 2000 sampled paths of each trajectory family on the UR5, the two ends' tool
//! points and joint angles as CSV (the data of `docs/trajectory-families.png`, drawn by
//! `python/tools/plot_trajectory_families.py`):
//!
//! ```text
//! cargo run --release -p idlearn-harness --example trajectory_families -- OUT.csv [N]
//! ```
//!
//! - `joint_box`: today's sampler, [`TrajectorySampler::paper`] with wrist 3 held at its random
//!   start angle (the harness's default), the UR5's default joint box and workspace margins;
//! - `tool_points`: [`ToolPointSampler::paper`] with wrist 3 held at its home angle.
//!
//! Path `i` of either family is drawn from `seed::rng(0, Stream::Trajectory, &[0, i])`, the
//! stream of the benchmark's trajectory `i` of case 0 at seed 0. Each row is one end of one
//! path: `family,path,end,x,y,z,q1,...,q6` (m, rad), the tool origin by forward kinematics.
//! Comment lines (`#`) give the tool-point shell and the shoulder.

use std::error::Error;
use std::fmt::Write as _;

use controllers::{ToolPointSampler, TrajectorySampler};
use harness::seed::{self, Stream};

/// Wrist 3, held by both families.
const WRIST_3: usize = 5;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: trajectory_families OUT.csv [N]")?;
    let n: u64 = args.next().map_or(Ok(2000), |s| s.parse())?;
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
    let model = dynamics::Model::from_urdf_file(urdf, "tool0")?;
    let mut data = dynamics::Data::new(&model);

    let mut joint_box = TrajectorySampler::paper(&model)?.holding(&[WRIST_3])?;
    let mut tool_points = ToolPointSampler::paper(&model)?.holding(&[WRIST_3])?;
    let shell = &tool_points.settings().shell;
    let shoulder = tool_points.shoulder();
    let mut csv = String::new();
    writeln!(
        csv,
        "# shell min_radius={} max_radius={} min_height={} max_height={} min_axis_distance={}",
        shell.min_radius,
        shell.max_radius,
        shell.min_height,
        shell.max_height,
        shell.min_axis_distance
    )?;
    writeln!(
        csv,
        "# shoulder x={} y={} z={}",
        shoulder.x, shoulder.y, shoulder.z
    )?;
    writeln!(csv, "family,path,end,x,y,z,q1,q2,q3,q4,q5,q6")?;
    for i in 0..n {
        let rng = || seed::rng(0, Stream::Trajectory, &[0, i]);
        let paths = [
            ("joint_box", joint_box.sample(&mut rng())?),
            ("tool_points", tool_points.sample(&mut rng())?),
        ];
        for (family, path) in paths {
            for (end, q) in [("start", path.start()), ("target", path.target())] {
                dynamics::forward_kinematics(&model, &mut data, q)?;
                let p = data.world_from_tool.translation.vector;
                write!(csv, "{family},{i},{end},{},{},{}", p.x, p.y, p.z)?;
                for qj in q {
                    write!(csv, ",{qj}")?;
                }
                csv.push('\n');
            }
        }
    }
    std::fs::write(&out, csv)?;
    println!("{out}: {n} paths of each family");
    Ok(())
}
