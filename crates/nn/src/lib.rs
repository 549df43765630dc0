//! Dense tanh MLPs for learned inverse dynamics: inference, backward pass and online updates
//! with PyTorch's exact SGD and Adam rules, and safetensors weights in PyTorch's layout.
//!
//! The paper's model (Table I) is a [`Bank`] of independent per-joint nets, each
//! 17 → 200 → 200 → 200 → 1 with tanh, trained offline by `python -m idlearn.training` and
//! updated online on a [`SampleWindow`] of recent samples. Model and data are split: a
//! [`Bank`] holds parameters only, a [`BankData`] holds every buffer a pass needs, so that
//! prediction and update do not allocate. A [`ParallelBank`] runs the nets of a bank on
//! several threads with bitwise the same results.
//!
//! ```
//! use idlearn_nn::{Bank, BankConfig, BankData, Normalizer, SampleWindow};
//!
//! let config = BankConfig::table_i();
//! let mut bank = Bank::new_random(&config, Normalizer::identity(17, 5), 7)?;
//! let mut data = BankData::new(&bank, 1);
//! let mut window = SampleWindow::new(17, 5, 1);
//! let (q, qd, qdd) = ([0.1; 6], [0.0; 6], [0.5; 6]);
//! let mut x = [0.0; 17];
//! config.assemble_input(&q, &qd, &qdd, &mut x)?;
//! let mut tau = [0.0; 5];
//! bank.predict(&mut data, &x, &mut tau)?;
//! window.push(&x, &[1.0, 2.0, 3.0, 4.0, 5.0])?;
//! bank.sgd_step(&mut data, &window, 1e-3)?;
//! # Ok::<(), idlearn_nn::NnError>(())
//! ```

mod aligned;
mod bank;
mod error;
mod kernels;
mod layout;
mod linear;
mod mlp;
mod normalize;
pub mod optim;
mod parallel;
mod step_size;
mod weights;
mod window;

pub use bank::{Bank, BankData};
pub use error::NnError;
pub use layout::{BankConfig, Feature, Signal};
pub use linear::Linear;
pub use mlp::{Mlp, MlpData};
pub use normalize::Normalizer;
pub use optim::{Adam, AdamConfig, Gradients, Optimizer, Sgd, SgdConfig};
pub use parallel::{ParallelBank, SPIN_BEFORE_PARK};
pub use step_size::StepSize;
pub use weights::{METADATA_FORMAT, METADATA_VERSION};
pub use window::SampleWindow;
