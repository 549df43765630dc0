//! The size of a plain SGD step: a learning rate, optionally capped by the stochastic Polyak
//! step.

use crate::NnError;

/// The rate of one plain SGD step on a minibatch loss `L ≥ 0` with gradient `g = ∂L/∂θ`:
/// `r = min(lr, L / (c ‖g‖²))`, the stochastic Polyak step size with an upper bound (SPS_max,
/// Loizou, Vaswani, Laradji and Lacoste-Julien, "Stochastic Polyak Step-size for SGD",
/// AISTATS 2021), `c = polyak_c`; `polyak_c = 0` is plain SGD at `lr` (the cap is infinite).
///
/// Why a cap: for one sample's squared error `L = e²` the gradient is `g = 2e ∇f`, and a step at
/// rate `r` moves the output by `−2 r e ‖∇f‖²` to first order, leaving the error
/// `e (1 − 2 r ‖∇f‖²)`. Past `r = 1/‖∇f‖²` the step overshoots the sample by more than its
/// error, and online learning at a fixed rate can run away wherever the net's gradient is
/// large. At the cap, `r = L/(c ‖g‖²) = 1/(4 c ‖∇f‖²)`, the error becomes `e (1 − 1/(2c))`: `c =
/// 1/2` removes it (the normalised LMS step with `μ = 1`), `c = 1/4` flips its sign at equal
/// size, the edge of stability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSize {
    /// The learning rate, the rate whenever the cap is higher.
    pub lr: f64,
    /// `c` of the cap `L / (c ‖g‖²)`; 0 for no cap.
    pub polyak_c: f64,
}

impl StepSize {
    /// Plain SGD at `lr`, no cap.
    pub fn plain(lr: f64) -> StepSize {
        StepSize { lr, polyak_c: 0.0 }
    }

    /// Checks that both numbers are finite and not negative.
    pub fn check(&self) -> Result<(), NnError> {
        for (what, value) in [("learning rate", self.lr), ("Polyak c", self.polyak_c)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(NnError::InvalidConfig {
                    message: format!("{what} {value}: must be finite and >= 0"),
                });
            }
        }
        Ok(())
    }

    /// The rate of a step on loss `loss` whose gradient has squared norm `gradient_norm_sq()`;
    /// the norm is not computed without a cap (`polyak_c = 0`).
    ///
    /// Always inlined: the SIMD pass that calls it passes the norm's kernels in the closure,
    /// and a closure compiled outside that pass loses its target features (each multiply-add
    /// becomes a function call, a tenth of the online step).
    #[inline(always)]
    pub fn rate(&self, loss: f64, gradient_norm_sq: impl FnOnce() -> f64) -> f64 {
        if self.polyak_c == 0.0 {
            return self.lr;
        }
        let cap = self.polyak_c * gradient_norm_sq();
        if cap > 0.0 {
            self.lr.min(loss / cap)
        } else {
            self.lr
        }
    }
}

impl From<f64> for StepSize {
    fn from(lr: f64) -> StepSize {
        StepSize::plain(lr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_is_the_learning_rate_below_the_cap_and_the_cap_above_it() {
        let step = StepSize {
            lr: 0.1,
            polyak_c: 0.5,
        };
        // cap = L/(c‖g‖²) = 2/(0.5 · 8) = 0.5 > lr
        assert_eq!(step.rate(2.0, || 8.0), 0.1);
        // cap = 2/(0.5 · 800) = 0.005 < lr
        assert!((step.rate(2.0, || 800.0) - 0.005).abs() < 1e-15);
        // no gradient, no cap
        assert_eq!(step.rate(0.0, || 0.0), 0.1);
        assert_eq!(
            StepSize::plain(0.1).rate(2.0, || unreachable!("no cap, no norm")),
            0.1
        );
    }

    #[test]
    fn negative_or_non_finite_numbers_are_refused() {
        for (lr, c) in [
            (-1e-3, 0.0),
            (f64::NAN, 0.0),
            (1e-3, -0.5),
            (1e-3, f64::INFINITY),
        ] {
            let step = StepSize { lr, polyak_c: c };
            assert!(step.check().is_err(), "{step:?}");
        }
        assert!(
            StepSize {
                lr: 1e-3,
                polyak_c: 0.25
            }
            .check()
            .is_ok()
        );
    }
}
