//! Weights files: round trip, and one typed error for each kind of malformed file (the
//! malformed files are written here by editing a valid one).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;

use idlearn_nn::{Bank, BankConfig, NnError, Normalizer};
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};

fn bank() -> Bank {
    let config = BankConfig::joint_space(6, 5, 5, vec![8, 8, 8]);
    let normalizer = Normalizer::new(
        (0..17).map(|i| f64::from(i) * 0.1).collect(),
        (0..17).map(|i| 1.0 + f64::from(i)).collect(),
        vec![1.0, 2.0, 3.0, 4.0, 5.0],
        vec![10.0, 20.0, 30.0, 40.0, 50.0],
    )
    .unwrap();
    Bank::new_random(&config, normalizer, 42).unwrap()
}

type Tensor = (Dtype, Vec<usize>, Vec<u8>);

/// Re-serialises a valid file after `edit` has changed its tensors or metadata.
fn rewrite(
    edit: impl FnOnce(&mut HashMap<String, Tensor>, &mut HashMap<String, String>),
) -> Vec<u8> {
    let bytes = bank().to_safetensors().unwrap();
    let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
    let mut metadata = header.metadata().clone().unwrap();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let mut tensors: HashMap<String, Tensor> = file
        .iter()
        .map(|(name, t)| {
            (
                name.to_string(),
                (t.dtype(), t.shape().to_vec(), t.data().to_vec()),
            )
        })
        .collect();
    edit(&mut tensors, &mut metadata);
    let views: Vec<(String, TensorView<'_>)> = tensors
        .iter()
        .map(|(name, (dtype, shape, data))| {
            (
                name.clone(),
                TensorView::new(*dtype, shape.clone(), data).unwrap(),
            )
        })
        .collect();
    safetensors::serialize(views, Some(metadata)).unwrap()
}

fn load(bytes: &[u8]) -> NnError {
    Bank::from_safetensors(bytes).expect_err("a malformed file must not load")
}

#[test]
fn save_then_load_gives_the_same_bank_and_keeps_provenance() {
    let mut original = bank();
    original.set_provenance("dataset_sha256", "abc123").unwrap();
    assert!(original.set_provenance("format", "x").is_err());
    let path = std::env::temp_dir().join(format!(
        "idlearn-nn-roundtrip-{}.safetensors",
        std::process::id()
    ));
    original.save(&path).unwrap();
    let loaded = Bank::load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(loaded, original);
    assert_eq!(
        loaded
            .provenance()
            .get("dataset_sha256")
            .map(String::as_str),
        Some("abc123")
    );
}

#[test]
fn layout_is_pytorch_naming_with_out_in_weights() {
    let bytes = bank().to_safetensors().unwrap();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let w0 = file.tensor("net0.layers.0.weight").unwrap();
    assert_eq!((w0.dtype(), w0.shape()), (Dtype::F32, &[8usize, 17][..]));
    assert_eq!(
        file.tensor("net4.layers.6.weight").unwrap().shape(),
        &[1, 8]
    );
    assert_eq!(file.tensor("output_std").unwrap().dtype(), Dtype::F64);
    // row-major [out, in]: element (1, 2) is at flat index 1·17 + 2
    let w = bank().nets()[0].layers()[0].weight()[17 + 2];
    let data = w0.data();
    let stored = f32::from_le_bytes(data[4 * 19..4 * 20].try_into().unwrap());
    assert_eq!(stored, w);
}

#[test]
fn missing_tensor_is_named() {
    let bytes = rewrite(|t, _| {
        t.remove("net1.layers.2.bias");
    });
    assert!(
        matches!(load(&bytes), NnError::MissingTensor { tensor } if tensor == "net1.layers.2.bias")
    );
    let bytes = rewrite(|t, _| {
        t.remove("output_std");
    });
    assert!(matches!(load(&bytes), NnError::MissingTensor { tensor } if tensor == "output_std"));
}

#[test]
fn wrong_shape_is_named() {
    let bytes = rewrite(|t, _| {
        t.insert("input_mean".into(), (Dtype::F64, vec![16], vec![0; 16 * 8]));
    });
    assert!(
        matches!(load(&bytes), NnError::WrongShape { tensor, expected, found }
        if tensor == "input_mean" && expected == vec![17] && found == vec![16])
    );
    let bytes = rewrite(|t, _| {
        t.insert(
            "net3.layers.0.weight".into(),
            (Dtype::F32, vec![8, 16], vec![0; 8 * 16 * 4]),
        );
    });
    assert!(
        matches!(load(&bytes), NnError::WrongShape { tensor, .. } if tensor == "net3.layers.0.weight")
    );
    let bytes = rewrite(|t, _| {
        t.insert(
            "net2.layers.2.bias".into(),
            (Dtype::F32, vec![7], vec![0; 7 * 4]),
        );
    });
    assert!(
        matches!(load(&bytes), NnError::WrongShape { tensor, .. } if tensor == "net2.layers.2.bias")
    );
}

#[test]
fn wrong_dtype_is_named() {
    let bytes = rewrite(|t, _| {
        t.insert(
            "net0.layers.4.weight".into(),
            (Dtype::F64, vec![8, 8], vec![0; 64 * 8]),
        );
    });
    assert!(
        matches!(load(&bytes), NnError::WrongDtype { tensor, expected: "F32", found }
        if tensor == "net0.layers.4.weight" && found == "F64")
    );
}

#[test]
fn inconsistent_widths_are_named() {
    // layer 2 of net 2 takes 6 inputs while layer 0 gives 8
    let bytes = rewrite(|t, _| {
        t.insert(
            "net2.layers.2.weight".into(),
            (Dtype::F32, vec![8, 6], vec![0; 48 * 4]),
        );
    });
    assert!(
        matches!(load(&bytes), NnError::InconsistentWidths { tensor, expected: 8, found: 6 }
        if tensor == "net2.layers.2.weight")
    );
}

#[test]
fn truncated_file_names_the_first_tensor_cut_off() {
    let bytes = bank().to_safetensors().unwrap();
    let (header_len, header) = SafeTensors::read_metadata(&bytes).unwrap();
    // the tensor whose data ends last is the one cut by dropping the final bytes
    let last = header.offset_keys().last().cloned().unwrap();
    let err = load(&bytes[..bytes.len() - 10]);
    assert!(
        matches!(&err, NnError::Truncated { tensor, available, .. }
        if *tensor == last && *available == bytes.len() - 10 - 8 - header_len),
        "{err}"
    );
    // a file cut inside its header is corrupt
    assert!(matches!(load(&bytes[..20]), NnError::Corrupt { .. }));
    assert!(matches!(load(&bytes[..4]), NnError::Corrupt { .. }));
}

#[test]
fn garbage_and_metadata_problems_are_errors() {
    let mut garbage = 16u64.to_le_bytes().to_vec();
    garbage.extend(b"{not json at all");
    assert!(matches!(load(&garbage), NnError::Corrupt { .. }));
    let bytes = rewrite(|_, m| {
        m.remove("inputs");
    });
    assert!(matches!(load(&bytes), NnError::Metadata { key, .. } if key == "inputs"));
    let bytes = rewrite(|_, m| {
        m.insert("activation".into(), "relu".into());
    });
    assert!(matches!(load(&bytes), NnError::Metadata { key, .. } if key == "activation"));
    let bytes = rewrite(|t, _| {
        let w = t.remove("net0.layers.0.weight").unwrap();
        t.insert("nets.0.layers.0.weight".into(), w.clone());
        t.insert("net0.layers.0.weight".into(), w);
    });
    assert!(
        matches!(load(&bytes), NnError::UnexpectedTensor { tensor } if tensor == "nets.0.layers.0.weight")
    );
    let err = Bank::load("/nonexistent/dir/weights.safetensors").unwrap_err();
    assert!(matches!(err, NnError::Io { .. }));
}

#[test]
fn non_finite_weights_and_non_positive_std_are_named() {
    let bytes = rewrite(|t, _| {
        let (_, _, data) = t.get_mut("net1.layers.0.bias").unwrap();
        data[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
    });
    assert!(
        matches!(load(&bytes), NnError::InvalidValue { tensor, index: 3, .. } if tensor == "net1.layers.0.bias")
    );
    let bytes = rewrite(|t, _| {
        let (_, _, data) = t.get_mut("input_std").unwrap();
        data[8 * 5..8 * 6].copy_from_slice(&0.0f64.to_le_bytes());
    });
    assert!(
        matches!(load(&bytes), NnError::InvalidValue { tensor, index: 5, .. } if tensor == "input_std")
    );
}
