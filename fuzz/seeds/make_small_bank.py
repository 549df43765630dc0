"""Writes small_bank.safetensors (and small_bank_indented.safetensors, the same with an
indented header): a 3-input, 2-net bank (hidden width 3) in the layout of
crates/nn/src/weights.rs, with the standard library only, so the fuzz seed and the replay
test's expected prediction come from an implementation independent of the Rust writer.

Run from this folder: python3 make_small_bank.py (prints the expected torques at the
input mean, which tests/integration/fuzz_regressions.rs in crates/nn checks).
"""

import json
import math
import struct

INPUTS = ["q0", "qd0", "qdd0"]
HIDDEN = 3
N_NETS = 2


def value(k: int, i: int) -> float:
    """A deterministic weight in [-0.5, 0.5], exactly representable in f32."""
    return ((7 * k + 3 * i) % 11 - 5) / 10.0


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


tensors = []  # (name, dtype, shape, values)
params = {}
for k in range(N_NETS):
    w0 = [value(k, i) for i in range(HIDDEN * len(INPUTS))]
    b0 = [value(k, 100 + i) for i in range(HIDDEN)]
    w1 = [value(k, 200 + i) for i in range(HIDDEN)]
    b1 = [value(k, 300)]
    params[k] = (w0, b0, w1, b1)
    tensors += [
        (f"net{k}.layers.0.weight", "F32", [HIDDEN, len(INPUTS)], w0),
        (f"net{k}.layers.0.bias", "F32", [HIDDEN], b0),
        (f"net{k}.layers.2.weight", "F32", [1, HIDDEN], w1),
        (f"net{k}.layers.2.bias", "F32", [1], b1),
    ]
input_mean = [0.5, -1.0, 2.0]
input_std = [2.0, 0.5, 4.0]
output_mean = [10.0, -3.0]
output_std = [4.0, 0.25]
tensors += [
    ("input_mean", "F64", [3], input_mean),
    ("input_std", "F64", [3], input_std),
    ("output_mean", "F64", [2], output_mean),
    ("output_std", "F64", [2], output_std),
]

header = {
    "__metadata__": {
        "format": "idlearn-bank",
        "version": "1",
        "inputs": ",".join(INPUTS),
        "outputs": ",".join(f"tau{k}" for k in range(N_NETS)),
        "activation": "tanh",
        "dtype": "F32",
    }
}
data = b""
for name, dtype, shape, values in tensors:
    fmt = "<%d%s" % (len(values), "f" if dtype == "F32" else "d")
    blob = struct.pack(fmt, *values)
    header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(blob)]}
    data += blob
# The compact file, and one whose header is indented: overwriting its whitespace keeps the
# header length right, so the fuzzer reaches the bank checks with longer names and values.
for path, indent in [("small_bank", None), ("small_bank_indented", 16)]:
    separators = (",", ":") if indent is None else None
    text = json.dumps(header, indent=indent, separators=separators).encode()
    text += b" " * (-len(text) % 8)
    with open(f"weights_loader/{path}.safetensors", "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + data)

# At the input mean the standardised input is zero, so net k outputs
# w1 . tanh(b0) + b1, denormalised by output_std and output_mean.
for k in range(N_NETS):
    w0, b0, w1, b1 = params[k]
    y = sum(f32(w) * math.tanh(f32(b)) for w, b in zip(w1, b0)) + f32(b1[0])
    print(f"tau{k} at the input mean: {y * output_std[k] + output_mean[k]!r}")
