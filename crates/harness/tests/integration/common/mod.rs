//! What the harness's integration tests share: the repository's assets, its cases, and the
//! harness with the shipped weights.
#![allow(dead_code, clippy::unwrap_used)]

use harness::{
    Assets, CaseSpec, ClosedLoop, ControllerKind, NamedCase, Robot, RobotSpec, RunOptions, Testbed,
};

/// The repository's `assets/`.
pub fn assets() -> Assets {
    Assets::locate(None).unwrap()
}

/// The repository's robot `name` (`assets/robots/<name>.toml`).
pub fn robot(name: &str) -> Robot {
    assets().robot(&RobotSpec::Name(name.to_owned())).unwrap()
}

/// The repository's UR5.
pub fn ur5() -> Robot {
    robot("ur5")
}

/// `assets/cases/case<n>.toml` on the UR5.
pub fn case(n: u64) -> NamedCase {
    assets().case_on(&CaseSpec::Number(n), &ur5()).unwrap()
}

/// The benchmark of `plan` over `cases` on the repository's UR5 at the default options.
pub fn ur5_bench(cases: &[CaseSpec], plan: harness::bench::BenchPlan) -> harness::bench::Bench {
    ur5_bench_on(cases, plan, RunOptions::default())
}

/// The benchmark of `plan` over `cases` on the repository's UR5 under `options`.
pub fn ur5_bench_on(
    cases: &[CaseSpec],
    plan: harness::bench::BenchPlan,
    options: RunOptions,
) -> harness::bench::Bench {
    let testbed = ur5_setup(options, &plan.controllers)
        .with_cases(cases)
        .unwrap();
    harness::bench::Bench::on(testbed, plan).unwrap()
}

/// The repository's UR5 under `options`, ready to run `kinds` (with the shipped
/// weights where one needs them).
pub fn ur5_setup(options: RunOptions, kinds: &[ControllerKind]) -> Testbed {
    Testbed::new(assets(), ur5(), options, kinds, None).unwrap()
}

/// The harness on the repository's UR5 with the shipped weights.
pub fn shipped(options: RunOptions) -> ClosedLoop {
    ur5_setup(options, &[ControllerKind::Learned])
        .closed_loop()
        .clone()
}
