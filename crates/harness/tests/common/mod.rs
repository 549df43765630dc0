//! What the harness's integration tests share: the repository's assets, its cases, and the
//! harness with the shipped weights.
#![allow(dead_code, clippy::unwrap_used)]

use harness::{Assets, CaseSpec, ControllerKind, Harness, NamedCase, RunOptions, Setup};

/// The repository's `assets/`.
pub fn assets() -> Assets {
    Assets::locate(None).unwrap()
}

/// `assets/cases/case<n>.toml`.
pub fn case(n: u64) -> NamedCase {
    assets().case(&CaseSpec::Number(n)).unwrap()
}

/// The harness on the repository's UR5 with the shipped weights.
pub fn shipped(options: RunOptions) -> Harness {
    let setup = Setup::new(assets(), options, &[ControllerKind::Learned], None).unwrap();
    setup.harness().clone()
}
