//! Weights files: missing, truncated, mismatched, for the library and the binary, before any output.

use super::*;

type Tensors = BTreeMap<String, (Dtype, Vec<usize>, Vec<u8>)>;

/// The shipped weights re-serialised after `edit` changed their tensors or metadata.
pub(crate) fn rewrite(
    shipped: &[u8],
    edit: impl FnOnce(&mut Tensors, &mut HashMap<String, String>),
) -> Vec<u8> {
    let (_, header) = SafeTensors::read_metadata(shipped).unwrap();
    let mut metadata = header.metadata().clone().unwrap();
    let file = SafeTensors::deserialize(shipped).unwrap();
    let mut tensors: Tensors = file
        .iter()
        .map(|(name, t)| {
            let tensor = (t.dtype(), t.shape().to_vec(), t.data().to_vec());
            (name.to_string(), tensor)
        })
        .collect();
    edit(&mut tensors, &mut metadata);
    let views: Vec<(String, TensorView<'_>)> = tensors
        .iter()
        .map(|(name, (dtype, shape, data))| {
            let view = TensorView::new(*dtype, shape.clone(), data).unwrap();
            (name.clone(), view)
        })
        .collect();
    safetensors::serialize(views, Some(metadata)).unwrap()
}

/// Makes the weights file from the shipped bytes; `None`: no file at all.
type WeightsRow = Bad<fn(&[u8]) -> Option<Vec<u8>>, HarnessError>;

/// The shipped weights with tensor `name` replaced by zeros of `dtype` and `shape`.
fn replace_tensor(shipped: &[u8], name: &str, dtype: Dtype, shape: &[usize]) -> Option<Vec<u8>> {
    let bytes = shape.iter().product::<usize>() * dtype.bitsize() / 8;
    let tensor = (dtype, shape.to_vec(), vec![0; bytes]);
    Some(rewrite(shipped, |t, _| {
        t.insert(name.to_owned(), tensor);
    }))
}

/// The shipped weights with metadata `key` set to `value`.
fn set_metadata(shipped: &[u8], key: &str, value: &str) -> Option<Vec<u8>> {
    Some(rewrite(shipped, |_, m| {
        m.insert(key.to_owned(), value.to_owned());
    }))
}

/// The shipped bank's inputs: q and qd of the six joints, qdd of the first five.
const SHIPPED_INPUTS: &str = "q0,q1,q2,q3,q4,q5,qd0,qd1,qd2,qd3,qd4,qd5,qdd0,qdd1,qdd2,qdd3,qdd4";

fn weights_rows() -> Vec<WeightsRow> {
    vec![
        Bad {
            name: "missing file",
            input: |_| None,
            variant: variant!(HarnessError::Io { .. }),
            names: &["weights.safetensors", "No such file"],
        },
        Bad {
            name: "empty file",
            input: |_| Some(Vec::new()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "not a safetensors file",
            input: |_| Some(b"PK\x03\x04 a zip archive, not weights".to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "truncated inside the header",
            input: |b| Some(b[..100].to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "truncated inside the data",
            input: |b| Some(b[..b.len() - 1000].to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Truncated { .. })),
            names: &["truncated file: tensor `", "needs bytes up to"],
        },
        Bad {
            name: "wrong tensor shape",
            input: |b| replace_tensor(b, "net2.layers.2.bias", Dtype::F32, &[199]),
            variant: variant!(HarnessError::Nn(NnError::WrongShape { .. })),
            names: &["tensor `net2.layers.2.bias` has shape [199], expected [200]"],
        },
        Bad {
            name: "wrong dtype",
            input: |b| replace_tensor(b, "output_std", Dtype::F32, &[5]),
            variant: variant!(HarnessError::Nn(NnError::WrongDtype { .. })),
            names: &["tensor `output_std` has dtype F32, expected F64"],
        },
        Bad {
            name: "wrong input width",
            input: |b| set_metadata(b, "inputs", SHIPPED_INPUTS.trim_end_matches(",qdd4")),
            variant: variant!(HarnessError::Nn(NnError::WrongShape { .. })),
            names: &["tensor `net0.layers.0.weight` has shape [200, 17], expected [200, 16]"],
        },
        Bad {
            name: "inconsistent layer widths",
            input: |b| replace_tensor(b, "net3.layers.4.weight", Dtype::F32, &[200, 150]),
            variant: variant!(HarnessError::Nn(NnError::InconsistentWidths { .. })),
            names: &["`net3.layers.4.weight` takes 150 inputs but the previous layer has 200"],
        },
        Bad {
            name: "fewer nets than the metadata lists",
            input: |b| set_metadata(b, "outputs", "tau0,tau1,tau2,tau3,tau4,tau5"),
            variant: variant!(HarnessError::Nn(NnError::MissingTensor { .. })),
            names: &["missing tensor `net5.layers.0.weight`"],
        },
        Bad {
            name: "more nets than the metadata lists",
            input: |b| {
                Some(rewrite(b, |t, _| {
                    let net0: Vec<_> = t.range("net0.".to_owned().."net1.".to_owned()).collect();
                    let net5: Tensors = net0
                        .into_iter()
                        .map(|(name, v)| (name.replacen("net0.", "net5.", 1), v.clone()))
                        .collect();
                    t.extend(net5);
                }))
            },
            variant: variant!(HarnessError::Nn(NnError::UnexpectedTensor { .. })),
            names: &["unexpected tensor `net5.layers."],
        },
        Bad {
            name: "NaN weight",
            input: |b| {
                Some(rewrite(b, |t, _| {
                    let (_, _, data) = t.get_mut("net1.layers.0.bias").unwrap();
                    data[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
                }))
            },
            variant: variant!(HarnessError::Nn(NnError::InvalidValue { .. })),
            names: &["tensor `net1.layers.0.bias` holds an invalid value at index 3: NaN"],
        },
        Bad {
            name: "a bank for a 7-joint arm",
            input: |_| {
                let normalizer =
                    Normalizer::new(vec![0.0; 21], vec![1.0; 21], vec![0.0; 7], vec![1.0; 7]);
                let config = BankConfig::joint_space(7, 7, 7, vec![4]);
                let bank = Bank::new_random(&config, normalizer.unwrap(), 0).unwrap();
                Some(bank.to_safetensors().unwrap())
            },
            variant: variant!(HarnessError::Controller(
                ControllerError::BankMismatch { .. }
            )),
            names: &["the bank refers to joint 6 of a 6-joint model"],
        },
    ]
}

/// Writes row `i`'s weights file (or none) into a fresh folder of its own for `test` (the
/// tests run in parallel, and a fresh folder clears any earlier one of the same name); returns
/// the folder and the path.
fn weights_file(test: &str, i: usize, row: &WeightsRow) -> (PathBuf, PathBuf) {
    let dir = scratch_dir(&format!("bad_input_weights_{test}_{i}"));
    let path = dir.join("weights.safetensors");
    let shipped = shipped_weights();
    if let Some(bytes) = (row.input)(&shipped) {
        std::fs::write(&path, bytes).unwrap();
    }
    (dir, path)
}

#[test]
fn bad_weights_files_are_typed_errors() {
    let rows = weights_rows();
    let paths: Vec<PathBuf> = rows
        .iter()
        .enumerate()
        .map(|(i, row)| weights_file("library", i, row).1)
        .collect();
    let indexed: Vec<Bad<usize, HarnessError>> = rows
        .iter()
        .enumerate()
        .map(|(i, row)| Bad {
            name: row.name,
            input: i,
            variant: row.variant,
            names: row.names,
        })
        .collect();
    // through the front ends' path, unwrapped from the error that names the file
    expect_rejections(&indexed, |&i| {
        let assets = Assets::locate(None)?;
        match Testbed::new(
            assets,
            ur5_robot(),
            RunOptions::default(),
            &[ControllerKind::Learned],
            Some(&paths[i]),
        ) {
            Ok(_) => Ok(()),
            Err(HarnessError::Weights { origin, source }) => {
                assert_eq!(origin, text(&paths[i]), "the error names the file");
                Err(*source)
            }
            Err(other) => Err(other),
        }
    });
}

#[test]
fn bad_weights_files_fail_the_cli_before_any_output() {
    let calls: Vec<BadCall> = weights_rows()
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            let (dir, path) = weights_file("cli", i, row);
            let mut names: Vec<String> = row.names.iter().map(|s| (*s).to_owned()).collect();
            names.push(text(&path));
            let out = dir.join("results");
            let mcap = dir.join("run.mcap");
            [
                BadCall {
                    name: row.name,
                    args: args(&[
                        "run",
                        "--case",
                        "1",
                        "--controller",
                        "learned",
                        "--weights",
                        &text(&path),
                        "--mcap",
                        &text(&mcap),
                    ]),
                    names: names.clone(),
                    clean: Some(dir.clone()),
                },
                BadCall {
                    name: row.name,
                    args: quick_bench(&[
                        "--controllers",
                        "backstepping,learned",
                        "--weights",
                        &text(&path),
                        "--out",
                        &text(&out),
                    ]),
                    names,
                    clean: Some(dir),
                },
            ]
        })
        .collect();
    expect_cli_rejections(&calls);
}
