//! Per-step cost of every controller in a real closed loop, median and 99th percentile: a plain
//! timing loop (`Instant` around `torque` + `observe`, the plant step untimed) over the
//! trajectories of case 5 (payload picked and released, friction, damping), seed 1. Prints one
//! line per controller; criterion's `control_step` bench has the medians on synthetic states.
//!
//! `cargo bench -p idlearn-harness --bench controller_latency`
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::time::Instant;

use harness::{Assets, CaseSpec, ControllerKind, RobotSpec, RunOptions, Testbed};

const TRAJECTORIES: u64 = 4;

fn main() {
    let assets = Assets::locate(None).unwrap();
    let robot = assets.robot(&RobotSpec::default()).unwrap();
    let case = assets.case_on(&CaseSpec::Number(5), &robot).unwrap();
    let setup = Testbed::new(
        assets,
        robot,
        RunOptions::default(),
        &[ControllerKind::Learned],
        None,
    )
    .unwrap();
    let h = setup.closed_loop();
    println!("controller step (torque + observe), case 5, seed 1, {TRAJECTORIES} trajectories:");
    for kind in [
        ControllerKind::Backstepping,
        ControllerKind::Learned,
        ControllerKind::Pid,
        ControllerKind::Adaptive,
        ControllerKind::Observer,
    ] {
        let mut times = Vec::new();
        for index in 0..TRAJECTORIES {
            let mut episode = h.episode(&case, 1, index).unwrap();
            let mut controller = h.controller(&case, kind, 1, index).unwrap();
            let nq = h.model().nq();
            let (mut q, mut qd, mut tau) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
            while !episode.is_finished() {
                q.copy_from_slice(episode.state().q.as_slice());
                qd.copy_from_slice(episode.state().qd.as_slice());
                let reference = episode.reference();
                let start = Instant::now();
                controller.torque(&q, &qd, &reference, &mut tau).unwrap();
                let commanded = start.elapsed();
                episode.step(&tau).unwrap();
                let state = episode.state();
                let start = Instant::now();
                controller
                    .observe(state.qdd.as_slice(), state.tau_applied.as_slice())
                    .unwrap();
                times.push((commanded + start.elapsed()).as_secs_f64() * 1e6);
            }
        }
        times.sort_by(f64::total_cmp);
        let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
        println!(
            "  {:<13} median {:>7.2} µs   p99 {:>7.2} µs   max {:>7.2} µs   ({} steps)",
            kind.name(),
            at(0.5),
            at(0.99),
            at(1.0),
            times.len()
        );
    }
}
