"""assets/weights/README.md's table of the shipped models against the files: every shipped
weights file has its manifest, whose recorded SHA-256 is the file's, and one row in the table
with that hash, the manifest's epochs (kept) and its test loss at the kept epoch."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from idlearn.training import sha256_file

WEIGHTS = Path(__file__).resolve().parents[2] / "assets" / "weights"
ROW = re.compile(
    r"^\| [^|]+ \| `(?P<file>[^`]+)` \| `(?P<manifest>[^`]+)` \| [^|]+ \| "
    r"(?P<epochs>\d+) \((?P<kept>\d+)\) \| (?P<loss>[0-9.e-]+) \| `(?P<sha>[0-9a-f]{64})` \|$",
    re.M,
)


def rows() -> dict[str, re.Match[str]]:
    return {m["file"]: m for m in ROW.finditer((WEIGHTS / "README.md").read_text())}


@pytest.mark.parametrize("weights", sorted(p.name for p in WEIGHTS.glob("*.safetensors")))
def test_each_shipped_model_is_a_row_of_the_table_with_its_manifests_figures(weights: str) -> None:
    row = rows().get(weights)
    assert row is not None, f"{weights} has no row in assets/weights/README.md"
    manifest = json.loads((WEIGHTS / row["manifest"]).read_text())
    digest = sha256_file(WEIGHTS / weights)
    assert manifest["weights"]["sha256"] == digest
    assert row["sha"] == digest
    kept = manifest["best_epoch"]
    assert (int(row["epochs"]), int(row["kept"])) == (manifest["epochs_run"], kept)
    loss = manifest["test_loss"][kept - 1]
    assert math.isclose(float(row["loss"]), loss, rel_tol=0.05), (row["loss"], loss)


def test_every_row_names_a_shipped_file() -> None:
    assert sorted(rows()) == sorted(p.name for p in WEIGHTS.glob("*.safetensors"))
