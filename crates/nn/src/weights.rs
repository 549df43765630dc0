//! Weights files: safetensors in PyTorch's naming and layout, checked on load.
//!
//! A bank of `K` nets with `L` linear layers each is stored as
//!
//! | tensor | dtype | shape |
//! | --- | --- | --- |
//! | `net{k}.layers.{2l}.weight` | F32 | `[out, in]` (`nn.Linear` layout) |
//! | `net{k}.layers.{2l}.bias` | F32 | `[out]` |
//! | `input_mean`, `input_std` | F64 | `[n_inputs]` |
//! | `output_mean`, `output_std` | F64 | `[K]` |
//!
//! (`2l`: the Linear modules of `nn.Sequential(Linear, Tanh, …)` sit at even indices), and the
//! metadata map `format = "idlearn-bank"`, `version = "1"`, `inputs = "q0,…,qdd4"`,
//! `outputs = "tau0,…,tau4"`, `activation = "tanh"`, `dtype = "F32"`. The architecture is read
//! from the tensors' shapes. Other metadata keys (provenance) are kept and saved back.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use safetensors::tensor::{Metadata, TensorInfo, TensorView};
use safetensors::{Dtype, SafeTensorError, SafeTensors};

use crate::normalize::check_values;
use crate::{Bank, BankConfig, Linear, Mlp, NnError, Normalizer};

/// The `format` metadata value of a bank file.
pub const METADATA_FORMAT: &str = "idlearn-bank";
/// The `version` metadata value this crate writes and reads.
pub const METADATA_VERSION: &str = "1";

const KEYS: [&str; 6] = [
    "format",
    "version",
    "inputs",
    "outputs",
    "activation",
    "dtype",
];

impl Bank {
    /// Reads a bank from a safetensors file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, NnError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| NnError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_safetensors(&bytes)
    }

    /// Writes the bank as a safetensors file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), NnError> {
        let path = path.as_ref();
        let bytes = self.to_safetensors()?;
        std::fs::write(path, bytes).map_err(|source| NnError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Parses a bank from the bytes of a safetensors file, checking every tensor.
    pub fn from_safetensors(bytes: &[u8]) -> Result<Self, NnError> {
        let (header_len, metadata) =
            SafeTensors::read_metadata(bytes).map_err(|e| header_error(bytes, e))?;
        let file = File {
            bytes,
            data_start: 8 + header_len,
            metadata: &metadata,
        };
        let map = metadata
            .metadata()
            .as_ref()
            .ok_or_else(|| NnError::Metadata {
                key: "format".into(),
                message: "the file has no metadata map".into(),
            })?;
        let get = |key: &str| {
            map.get(key).ok_or_else(|| NnError::Metadata {
                key: key.into(),
                message: "missing".into(),
            })
        };
        expect_value("format", get("format")?, METADATA_FORMAT)?;
        expect_value("version", get("version")?, METADATA_VERSION)?;
        expect_value("activation", get("activation")?, "tanh")?;
        expect_value("dtype", get("dtype")?, "F32")?;
        let inputs = BankConfig::parse_inputs(get("inputs")?)?;
        let output_joints = BankConfig::parse_outputs(get("outputs")?)?;
        let (n_in, n_nets) = (inputs.len(), output_joints.len());

        let mut known = vec![
            "input_mean".to_string(),
            "input_std".into(),
            "output_mean".into(),
            "output_std".into(),
        ];
        let mut nets = Vec::with_capacity(n_nets);
        for k in 0..n_nets {
            let mut layers = Vec::new();
            let mut width = n_in;
            for l in 0.. {
                let w_name = format!("net{k}.layers.{}.weight", 2 * l);
                let b_name = format!("net{k}.layers.{}.bias", 2 * l);
                let Some(w_info) = metadata.info(&w_name) else {
                    if l == 0 {
                        return Err(NnError::MissingTensor { tensor: w_name });
                    }
                    break;
                };
                let [out, inp] = w_info.shape[..] else {
                    return Err(NnError::WrongShape {
                        tensor: w_name,
                        expected: vec![0, width],
                        found: w_info.shape.clone(),
                    });
                };
                if inp != width {
                    return Err(if l == 0 {
                        NnError::WrongShape {
                            tensor: w_name,
                            expected: vec![out, width],
                            found: w_info.shape.clone(),
                        }
                    } else {
                        NnError::InconsistentWidths {
                            tensor: w_name,
                            expected: width,
                            found: inp,
                        }
                    });
                }
                let weight = file.f32_tensor(&w_name, &[out, inp])?;
                let bias = file.f32_tensor(&b_name, &[out])?;
                layers.push(Linear::new(inp, out, weight, bias)?);
                known.extend([w_name, b_name]);
                width = out;
            }
            if width != 1 {
                let n_in = layers.last().map_or(0, Linear::in_features);
                let tensor = format!("net{k}.layers.{}.weight", 2 * (layers.len() - 1));
                return Err(NnError::WrongShape {
                    tensor,
                    expected: vec![1, n_in],
                    found: vec![width, n_in],
                });
            }
            nets.push(Mlp::new(layers)?);
        }
        if let Some(extra) = metadata
            .offset_keys()
            .into_iter()
            .find(|name| !known.contains(name))
        {
            return Err(NnError::UnexpectedTensor { tensor: extra });
        }
        let normalizer = Normalizer::new(
            file.f64_tensor("input_mean", n_in)?,
            file.f64_tensor("input_std", n_in)?,
            file.f64_tensor("output_mean", n_nets)?,
            file.f64_tensor("output_std", n_nets)?,
        )?;
        check_range(&nets, &normalizer)?;
        let hidden = nets.first().map(|n: &Mlp| n.widths()).unwrap_or_default();
        let hidden = hidden
            .get(1..hidden.len().saturating_sub(1))
            .unwrap_or_default()
            .to_vec();
        let config = BankConfig {
            inputs,
            output_joints,
            hidden,
        };
        let mut bank = Bank::new(config, nets, normalizer)?;
        bank.provenance = map
            .iter()
            .filter(|(k, _)| !KEYS.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(bank)
    }

    /// Serialises the bank to the bytes of a safetensors file.
    pub fn to_safetensors(&self) -> Result<Vec<u8>, NnError> {
        let mut tensors: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = Vec::new();
        for (k, net) in self.nets().iter().enumerate() {
            for (l, layer) in net.layers().iter().enumerate() {
                let (out, inp) = (layer.out_features(), layer.in_features());
                tensors.push((
                    format!("net{k}.layers.{}.weight", 2 * l),
                    Dtype::F32,
                    vec![out, inp],
                    f32_bytes(layer.weight()),
                ));
                tensors.push((
                    format!("net{k}.layers.{}.bias", 2 * l),
                    Dtype::F32,
                    vec![out],
                    f32_bytes(layer.bias()),
                ));
            }
        }
        let n = self.normalizer();
        for (name, values) in [
            ("input_mean", n.input_mean()),
            ("input_std", n.input_std()),
            ("output_mean", n.output_mean()),
            ("output_std", n.output_std()),
        ] {
            tensors.push((
                name.to_string(),
                Dtype::F64,
                vec![values.len()],
                f64_bytes(values),
            ));
        }
        let mut map: HashMap<String, String> = self
            .provenance
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        for (key, value) in [
            ("format", METADATA_FORMAT.to_string()),
            ("version", METADATA_VERSION.to_string()),
            ("inputs", self.config().inputs_string()),
            ("outputs", self.config().outputs_string()),
            ("activation", "tanh".to_string()),
            ("dtype", "F32".to_string()),
        ] {
            map.insert(key.to_string(), value);
        }
        let views = tensors
            .iter()
            .map(|(name, dtype, shape, data)| {
                TensorView::new(*dtype, shape.clone(), data).map(|view| (name.as_str(), view))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| NnError::Corrupt {
                message: e.to_string(),
            })?;
        safetensors::serialize(views, Some(map)).map_err(|e| NnError::Corrupt {
            message: e.to_string(),
        })
    }

    /// Provenance metadata (keys other than the format keys), kept from load to save.
    pub fn provenance(&self) -> &BTreeMap<String, String> {
        &self.provenance
    }

    /// Sets a provenance metadata entry (e.g. the dataset hash) written on save.
    pub fn set_provenance(&mut self, key: &str, value: &str) -> Result<(), NnError> {
        if KEYS.contains(&key) {
            return Err(NnError::Metadata {
                key: key.into(),
                message: "reserved for the file format".into(),
            });
        }
        self.provenance.insert(key.to_string(), value.to_string());
        Ok(())
    }
}

/// Rejects weights whose forward pass overflows for standardised inputs in `[-1, 1]` (within
/// one standard deviation of the mean, the bulk of the training data). Every layer then reads
/// values in `[-1, 1]` (the later ones tanh outputs), so its row `i` stays within
/// `r_i = Σ_j |W_ij| + |b_i|`, the net's output `y` within its last layer's `r`, and the torque
/// `y · std + mean` within `r · std + |mean|`. The bounds must hold with a factor of two to
/// spare for the rounding of the f32 sums; otherwise f32 (for the torque, f64) overflows to
/// infinity and the next sum's `inf - inf` to NaN.
fn check_range(nets: &[Mlp], normalizer: &Normalizer) -> Result<(), NnError> {
    const SPARE: f64 = 2.0;
    for (k, net) in nets.iter().enumerate() {
        let mut output_bound = 0.0;
        for (l, layer) in net.layers().iter().enumerate() {
            let rows = layer.weight().chunks_exact(layer.in_features());
            for (i, (row, b)) in rows.zip(layer.bias()).enumerate() {
                let r = row
                    .iter()
                    .chain([b])
                    .map(|w| f64::from(w.abs()))
                    .sum::<f64>();
                if SPARE * r > f64::from(f32::MAX) {
                    return Err(NnError::Overflow {
                        tensor: format!("net{k}.layers.{}.weight", 2 * l),
                        index: i,
                        bound: r,
                    });
                }
                output_bound = r;
            }
        }
        let (std, mean) = (normalizer.output_std()[k], normalizer.output_mean()[k]);
        let torque_bound = SPARE * output_bound * std + mean.abs();
        if !torque_bound.is_finite() {
            return Err(NnError::Overflow {
                tensor: "output_std".into(),
                index: k,
                bound: torque_bound,
            });
        }
    }
    Ok(())
}

fn expect_value(key: &str, found: &str, expected: &str) -> Result<(), NnError> {
    if found == expected {
        Ok(())
    } else {
        Err(NnError::Metadata {
            key: key.into(),
            message: format!("`{found}`, expected `{expected}`"),
        })
    }
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A parsed file: the raw bytes and the validated header.
struct File<'a> {
    bytes: &'a [u8],
    data_start: usize,
    metadata: &'a Metadata,
}

impl File<'_> {
    /// The tensor `name`, checked for presence, dtype and shape.
    fn info(
        &self,
        name: &str,
        dtype: Dtype,
        shape: &[usize],
    ) -> Result<(&TensorInfo, &[u8]), NnError> {
        let info = self
            .metadata
            .info(name)
            .ok_or_else(|| NnError::MissingTensor {
                tensor: name.into(),
            })?;
        if info.dtype != dtype {
            return Err(NnError::WrongDtype {
                tensor: name.into(),
                expected: if dtype == Dtype::F32 { "F32" } else { "F64" },
                found: format!("{:?}", info.dtype),
            });
        }
        if info.shape != shape {
            return Err(NnError::WrongShape {
                tensor: name.into(),
                expected: shape.to_vec(),
                found: info.shape.clone(),
            });
        }
        // read_metadata checked that the offsets tile the data section to the end of the file
        let (s, e) = info.data_offsets;
        let data = self
            .bytes
            .get(self.data_start + s..self.data_start + e)
            .ok_or_else(|| NnError::Truncated {
                tensor: name.into(),
                needed: e,
                available: self.bytes.len().saturating_sub(self.data_start),
            })?;
        Ok((info, data))
    }

    fn f32_tensor(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, NnError> {
        let (_, data) = self.info(name, Dtype::F32, shape)?;
        let values: Vec<f32> = data
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(NnError::InvalidValue {
                tensor: name.into(),
                index,
                value: f64::from(values[index]),
            }),
            None => Ok(values),
        }
    }

    fn f64_tensor(&self, name: &str, len: usize) -> Result<Vec<f64>, NnError> {
        let (_, data) = self.info(name, Dtype::F64, &[len])?;
        let values: Vec<f64> = data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        check_values(name, &values, name.ends_with("_std"))?;
        Ok(values)
    }
}

/// Turns a header error into ours; an incomplete data section names the first tensor cut off.
fn header_error(bytes: &[u8], error: SafeTensorError) -> NnError {
    if matches!(error, SafeTensorError::MetadataIncompleteBuffer)
        && let Some(truncated) = first_truncated_tensor(bytes)
    {
        return truncated;
    }
    NnError::Corrupt {
        message: error.to_string(),
    }
}

/// Reads the JSON header by hand to find the first tensor whose data lies past the end.
fn first_truncated_tensor(bytes: &[u8]) -> Option<NnError> {
    let n = usize::try_from(u64::from_le_bytes(bytes.get(..8)?.try_into().ok()?)).ok()?;
    let header: serde_json::Value =
        serde_json::from_slice(bytes.get(8..8usize.checked_add(n)?)?).ok()?;
    let available = bytes.len() - 8 - n;
    let mut tensors: Vec<(String, usize)> = header
        .as_object()?
        .iter()
        .filter_map(|(name, info)| {
            let end = info.get("data_offsets")?.get(1)?.as_u64()?;
            Some((name.clone(), usize::try_from(end).ok()?))
        })
        .collect();
    tensors.sort_by_key(|(_, end)| *end);
    let (tensor, needed) = tensors.into_iter().find(|(_, end)| *end > available)?;
    Some(NnError::Truncated {
        tensor,
        needed,
        available,
    })
}
