//! Bytes of a safetensors file → `nn::Bank`, then one prediction and a save/load round trip.
//!
//! Oracles: no panic, hang or huge allocation anywhere; every rejection is an `NnError` whose
//! message formats; a bank that loads predicts finite torques at the input mean and at a corner
//! of the one-standard-deviation box around it (standardised inputs in `[-1, 1]`, where the
//! loader promises no overflow), assembles its input from a joint state or reports the state's
//! size, and saves to bytes that load back to the same bank.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nn::{Bank, BankData, NnError};

/// Joint-state length offered to `assemble_input`: the bank either fits or says what it needs.
const STATE_LEN: usize = 8;

fuzz_target!(|bytes: &[u8]| {
    match Bank::from_safetensors(bytes) {
        Ok(bank) => exercise(&bank, bytes),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});

fn exercise(bank: &Bank, bytes: &[u8]) {
    let mut data = BankData::new(bank, 1);
    let mut tau = vec![0.0; bank.n_nets()];
    // the input mean, then a corner of the one-standard-deviation box picked by the input
    let n = bank.normalizer();
    for corner in [None, Some(bytes)] {
        let x: Vec<f64> = (0..bank.n_inputs())
            .map(|j| {
                let sign = corner.map_or(0.0, |b| {
                    if b.get(j % b.len().max(1)).is_some_and(|v| v & 1 == 1) {
                        1.0
                    } else {
                        -1.0
                    }
                });
                n.input_mean()[j] + sign * n.input_std()[j]
            })
            .collect();
        bank.predict(&mut data, &x, &mut tau)
            .expect("predict rejected an input of the bank's own size");
        // the loader guarantees finite torques where every standardised input is in [-1, 1];
        // `mean + std` may round to a point slightly outside, which is not checked
        let inside = x
            .iter()
            .enumerate()
            .all(|(j, &xj)| ((xj - n.input_mean()[j]) / n.input_std()[j]).abs() <= 1.0);
        assert!(
            !inside || tau.iter().all(|t| t.is_finite()),
            "non-finite prediction {tau:?} at {x:?}"
        );
    }

    let state = [0.1; STATE_LEN];
    let mut features = vec![0.0; bank.n_inputs()];
    match bank
        .config()
        .assemble_input(&state, &state, &state, &mut features)
    {
        Ok(()) => assert!(bank.config().n_joints() <= STATE_LEN),
        Err(NnError::SizeMismatch { expected, .. }) => assert!(expected > STATE_LEN),
        Err(e) => panic!("assemble_input: unexpected error {e}"),
    }

    let saved = bank.to_safetensors().expect("a loaded bank saves");
    let again = Bank::from_safetensors(&saved).expect("a saved bank loads");
    assert!(again == *bank, "save/load round trip changed the bank");
}
