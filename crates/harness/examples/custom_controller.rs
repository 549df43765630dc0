//! Benchmark a controller of your own against the built-ins: `Bench::with_controller` adds it
//! to the plan, and its runs, statistics (paired with backstepping's) and logs are a built-in's.
//!
//! This one is backstepping (paper eq. 14) with its torque scaled by a factor, built per run
//! from the run's context: the nominal model the built-ins get, never the plant.
//!
//! ```text
//! cargo run --release -p idlearn-harness --example custom_controller
//! ```

use std::sync::Arc;

use controllers::{Backstepping, Controller, ControllerError, Reference, Telemetry};
use harness::bench::{Bench, BenchPlan, Execution};
use harness::{CaseSpec, ControllerFactory, ControllerKind, RunRequest};

/// Backstepping with its torque command scaled by `gain`.
struct Scaled {
    inner: Backstepping,
    gain: f64,
}

impl Controller for Scaled {
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.inner.torque(q, qd, reference, tau)?;
        tau.iter_mut().for_each(|t| *t *= self.gain);
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}

fn main() -> Result<(), harness::HarnessError> {
    let request = RunRequest {
        cases: Some(vec![CaseSpec::Number(1), CaseSpec::Number(2)]),
        ..RunRequest::default()
    };
    let plan = BenchPlan {
        controllers: vec![ControllerKind::Backstepping],
        trajectories: 4,
        seed: 0,
    };
    let scaled: ControllerFactory = Arc::new(|context| {
        let inner = Backstepping::new(context.model.clone(), context.params.gains())?;
        Ok(Box::new(Scaled { inner, gain: 1.05 }) as Box<dyn Controller>)
    });
    let bench = Bench::new(&request, plan)?.with_controller("scaled", scaled)?;
    let report = bench.run(&Execution::default())?;
    print!("{}", report.text());
    Ok(())
}
