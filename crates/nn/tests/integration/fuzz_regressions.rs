//! What fuzzing the weights loader (`fuzz/`, target `weights_loader`, see `fuzz/README.md`)
//! turned up, pinned under `cargo test`, each test named after the bug it pins; and the
//! target's seeds, checked against the script that wrote them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_nn::{Bank, BankData, NnError};

const FUZZ: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz");

fn read(path: &str) -> Vec<u8> {
    std::fs::read(format!("{FUZZ}/{path}")).unwrap()
}

fn small_bank() -> Vec<u8> {
    read("seeds/weights_loader/small_bank.safetensors")
}

/// `file` with the F32 tensor `name` overwritten by `values` (same length).
fn with_f32(mut file: Vec<u8>, name: &str, values: &[f32]) -> Vec<u8> {
    let n = usize::try_from(u64::from_le_bytes(file[..8].try_into().unwrap())).unwrap();
    let header: serde_json::Value = serde_json::from_slice(&file[8..8 + n]).unwrap();
    let offsets = &header[name]["data_offsets"];
    let start = 8 + n + usize::try_from(offsets[0].as_u64().unwrap()).unwrap();
    let end = 8 + n + usize::try_from(offsets[1].as_u64().unwrap()).unwrap();
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    assert_eq!(bytes.len(), end - start, "{name} has another size");
    file[start..end].copy_from_slice(&bytes);
    file
}

/// The torques at the input mean and at the corners `mean ± std` of one input box.
fn predictions(bank: &Bank) -> Vec<Vec<f64>> {
    let n = bank.normalizer();
    let mut data = BankData::new(bank, 1);
    let mut out = Vec::new();
    for sign in [0.0, 1.0, -1.0] {
        let x: Vec<f64> = (0..bank.n_inputs())
            .map(|j| n.input_mean()[j] + sign * n.input_std()[j])
            .collect();
        let mut tau = vec![0.0; bank.n_nets()];
        bank.predict(&mut data, &x, &mut tau).unwrap();
        out.push(tau);
    }
    out
}

#[test]
fn small_seeds_load_and_predict_what_their_generator_computed() {
    // printed by fuzz/seeds/make_small_bank.py: a float64 forward pass of the same f32 weights
    let expected = [11.07260033273944, -3.034658788171717];
    for name in ["small_bank", "small_bank_indented"] {
        let bank =
            Bank::from_safetensors(&read(&format!("seeds/weights_loader/{name}.safetensors")))
                .unwrap();
        assert_eq!((bank.n_inputs(), bank.n_nets()), (3, 2));
        assert_eq!(bank.config().hidden, [3]);
        let at_mean = &predictions(&bank)[0];
        for (tau, e) in at_mean.iter().zip(expected) {
            assert!((tau - e).abs() < 1e-5 * e.abs(), "{name}: {tau} vs {e}");
        }
    }
}

#[test]
fn torque_overflowing_f64_through_output_std_is_rejected() {
    // Found by the fuzzer: finite weights whose net 0 outputs about 3e29, and output_std[0]
    // about 4e285, so the denormalised torque y * std was infinite at the input mean.
    let file = read("regressions/weights_loader/output_std_overflow.safetensors");
    let err = Bank::from_safetensors(&file).unwrap_err();
    assert!(
        matches!(err, NnError::Overflow { ref tensor, index: 0, bound } if tensor == "output_std" && bound.is_infinite()),
        "{err}"
    );
}

#[test]
fn layer_sums_past_half_f32_range_are_rejected_and_below_it_predict_finite() {
    // the same class in f32: net 1's output row sums |w| + |b| past f32::MAX / 2
    let big = with_f32(small_bank(), "net1.layers.2.weight", &[f32::MAX / 4.0; 3]);
    let err = Bank::from_safetensors(&big).unwrap_err();
    assert!(
        matches!(err, NnError::Overflow { ref tensor, index: 0, .. } if tensor == "net1.layers.2.weight"),
        "{err}"
    );
    let first = with_f32(small_bank(), "net0.layers.0.weight", &[f32::MAX / 4.0; 9]);
    assert!(matches!(
        Bank::from_safetensors(&first),
        Err(NnError::Overflow { index: 0, .. })
    ));
    // a sum of 3/8 f32::MAX is accepted, and the promise holds: finite torques within one
    // standard deviation of the input mean, where the f32 sums come closest to overflowing
    let near = with_f32(small_bank(), "net1.layers.2.weight", &[f32::MAX / 8.0; 3]);
    let bank = Bank::from_safetensors(&near).unwrap();
    for tau in predictions(&bank) {
        assert!(tau.iter().all(|t| t.is_finite()), "{tau:?}");
        assert!(tau[1].abs() > 1e36, "the large weights are in use: {tau:?}");
    }
}

#[test]
fn joint_index_past_usize_range_is_a_size_error_not_a_panic() {
    // Found reading the loader (one fuzzer mutation cannot lengthen a header and keep its
    // length prefix right): inputs `q0,qd0,qdd18446744073709551615` loaded, and then
    // `assemble_input` overflowed computing `n_joints` (debug) or indexed joint usize::MAX
    // (release).
    let file = read("regressions/weights_loader/joint_index_overflow.safetensors");
    let bank = Bank::from_safetensors(&file).unwrap();
    let config = bank.config();
    assert_eq!(config.n_joints(), usize::MAX);
    let state = [0.1; 6];
    let mut x = [0.0; 3];
    let err = config
        .assemble_input(&state, &state, &state, &mut x)
        .unwrap_err();
    assert!(
        matches!(
            err,
            NnError::SizeMismatch {
                what: "q",
                expected: usize::MAX,
                found: 6
            }
        ),
        "{err}"
    );
    assert!(matches!(
        config.assemble_target(&state, &mut [0.0; 2]),
        Err(NnError::SizeMismatch { what: "tau", .. })
    ));
}
