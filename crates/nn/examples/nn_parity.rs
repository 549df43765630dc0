//! File-based access to the bank for the PyTorch parity tests (`python/tests/test_nn_parity.py`).
//!
//! ```text
//! nn_parity forward WEIGHTS INPUTS OUT      INPUTS: `input` f64 [N, n_in] → OUT: `tau` f64 [N, n_nets]
//! nn_parity step WEIGHTS WINDOW OPT LR STEPS OUT
//!                                           WINDOW: `input` f64 [B, n_in], `target` f64 [B, n_nets];
//!                                           OPT: sgd | adam; STEPS steps on the same window
//! nn_parity resave WEIGHTS OUT              load, then save
//! ```

use std::path::Path;

use anyhow::{Context, Result, bail};
use idlearn_nn::{Adam, AdamConfig, Bank, BankData, SampleWindow, Sgd, SgdConfig};
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};

/// Reads the f64 matrix `name` of a safetensors file as rows.
fn read_matrix(bytes: &[u8], name: &str) -> Result<(usize, usize, Vec<f64>)> {
    let file = SafeTensors::deserialize(bytes)?;
    let t = file
        .tensor(name)
        .with_context(|| format!("tensor {name}"))?;
    let [rows, cols] = t.shape()[..] else {
        bail!("{name} must be 2-D")
    };
    if t.dtype() != Dtype::F64 {
        bail!("{name} must be F64");
    }
    let values = t
        .data()
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
    Ok((rows, cols, values))
}

fn forward(weights: &Path, inputs: &Path, out: &Path) -> Result<()> {
    let bank = Bank::load(weights)?;
    let bytes = std::fs::read(inputs)?;
    let (n, n_in, x) = read_matrix(&bytes, "input")?;
    if n_in != bank.n_inputs() {
        bail!(
            "input has {n_in} columns, the bank reads {}",
            bank.n_inputs()
        );
    }
    let mut data = BankData::new(&bank, 1);
    let mut tau = vec![0.0; n * bank.n_nets()];
    for (xi, ti) in x
        .chunks_exact(n_in)
        .zip(tau.chunks_exact_mut(bank.n_nets()))
    {
        bank.predict(&mut data, xi, ti)?;
    }
    let bytes: Vec<u8> = tau.iter().flat_map(|v| v.to_le_bytes()).collect();
    let view = TensorView::new(Dtype::F64, vec![n, bank.n_nets()], &bytes)?;
    std::fs::write(out, safetensors::serialize([("tau", view)], None)?)?;
    Ok(())
}

fn step(
    weights: &Path,
    window_path: &Path,
    optimizer: &str,
    lr: f64,
    steps: usize,
    out: &Path,
) -> Result<()> {
    let mut bank = Bank::load(weights)?;
    let bytes = std::fs::read(window_path)?;
    let (batch, n_in, inputs) = read_matrix(&bytes, "input")?;
    let (_, n_out, targets) = read_matrix(&bytes, "target")?;
    let mut window = SampleWindow::new(n_in, n_out, batch);
    for (x, t) in inputs.chunks_exact(n_in).zip(targets.chunks_exact(n_out)) {
        window.push(x, t)?;
    }
    let mut data = BankData::new(&bank, batch);
    let n_params = bank.n_params();
    match optimizer {
        "sgd" => {
            let mut sgd = Sgd::new(
                SgdConfig {
                    lr,
                    momentum: 0.0,
                    weight_decay: 0.0,
                },
                n_params,
            );
            for _ in 0..steps {
                bank.step(&mut data, &window, &mut sgd)?;
            }
        }
        "adam" => {
            let mut adam = Adam::new(
                AdamConfig {
                    lr,
                    ..AdamConfig::default()
                },
                n_params,
            );
            for _ in 0..steps {
                bank.step(&mut data, &window, &mut adam)?;
            }
        }
        other => bail!("unknown optimizer {other}"),
    }
    bank.save(out)?;
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args[..] {
        ["forward", w, x, out] => forward(w.as_ref(), x.as_ref(), out.as_ref()),
        ["step", w, window, opt, lr, steps, out] => step(
            w.as_ref(),
            window.as_ref(),
            opt,
            lr.parse()?,
            steps.parse()?,
            out.as_ref(),
        ),
        ["resave", w, out] => Ok(Bank::load(w)?.save(out)?),
        _ => bail!("usage: nn_parity forward|step|resave ... (see the source)"),
    }
}
