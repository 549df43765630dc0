"""The preset ``paper`` is the paper's recipe as printed ("Combined Online and Offline Inverse
Dynamics Learning for a Robot Manipulator"): its weights were trained on the paper's data by
Table I's recipe (read back from their manifest, whose dataset hash is the collection's), its
online parameters are eqs. 12-13 as printed, its trajectories 1540 steps in 5 s, and its
cases Table II's under the paper's friction rule. ``bench(preset="paper")`` runs it, and its
defaults yield to the caller's arguments.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn

ROOT = Path(__file__).resolve().parents[2]
ASSETS = ROOT / "assets"
PRESET = ASSETS / "presets" / "paper.toml"


def preset() -> dict[str, Any]:
    return tomllib.loads(PRESET.read_text())


def manifest() -> dict[str, Any]:
    weights = ASSETS / preset()["weights"]
    return json.loads(weights.with_suffix(".json").read_text())  # type: ignore[no-any-return]


def test_its_weights_follow_table_i_and_section_iv_b() -> None:
    m = manifest()
    h = m["hyperparameters"]
    # Table I: five nets (joints 1-5) of three hidden layers of 200 tanh units, Adam at 1e-3,
    # 200 epochs; no held-out data in the paper, so the last epoch is kept
    assert (h["epochs"], h["lr"], h["optimizer"], h["hidden"]) == (
        200,
        1e-3,
        "Adam",
        [200, 200, 200],
    )
    layout = m["layout"]
    assert layout["activation"] == "tanh" and layout["output_joints"] == [0, 1, 2, 3, 4]
    assert layout["widths"] == [17, 200, 200, 200, 1]
    assert h["val_fraction"] == 0 and m["epochs_run"] == 200 and m["best_epoch"] == 200
    # §IV-B: whole quintics of case 1 (0.2 kg known, no friction), every step, torques of the
    # nominal inverse dynamics at the desired acceleration with no feedback, no dither, every
    # joint moving; "nearly 100,000" samples
    data = m["dataset"]["metadata"]
    assert data["feedback"] == "none" and data["dither"] == "0" and data["stride"] == "1"
    assert data["window"] == data["steps_per_trajectory"] == "1540"
    assert data["hold_joints"] == "" and data["case"] == "case1"
    assert 95_000 <= int(data["samples"]) <= 105_000
    # 1540 steps in 5 s (§IV-D)
    assert float(data["duration"]) == 5.0
    assert idlearn.PAPER_STEPS == 1540
    assert pytest.approx(5.0, rel=1e-15) == idlearn.PAPER_DT * idlearn.PAPER_STEPS


def test_its_dataset_is_the_collection_its_manifest_names(tmp_path: Path) -> None:
    data = manifest()["dataset"]
    meta = data["metadata"]
    assert (meta["robot"], meta["case"]) == ("ur5", "case1")
    out = tmp_path / "paper.safetensors"
    binary = ROOT / "target" / "release" / "idlearn"
    # assets/weights/README.md's command, its options read back from the manifest
    options = {key: meta[key] for key in ("seed", "trajectories", "stride", "dither", "window")}
    done = subprocess.run(
        [str(binary), "collect"]
        + [f"--{key}={value}" for key, value in options.items()]
        + ["--feedback", meta["feedback"], "--hold-joints", meta["hold_joints"] or "none"]
        + ["--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert hashlib.sha256(out.read_bytes()).hexdigest() == data["sha256"]


def test_its_online_parameters_are_eqs_12_and_13_as_printed() -> None:
    p = preset()
    params = p["params"]
    # eq. 13, tau = f(q, qd, qdd_d) + w; eq. 12, w <- w + eta (qdd_d - qdd_a), one scalar eta;
    # plain SGD on the sliding window
    assert params["net_input"] == "desired" and params["offset_target"] == "desired"
    assert params["offset_scale"] == "scalar" and params["polyak_c"] == 0.0
    assert p["hold_joints"] == []
    # what the bench runs is what the file says, over the UR5's own parameters
    report = idlearn.bench(cases=[1], controllers=["learned"], trajectories=1, preset="paper")
    used = report.summary["parameters"]
    for key, value in params.items():
        assert used[key] == value, key
    assert report.summary["hold_joints"] == []
    assert report.summary["weights_sha256"] == manifest()["weights"]["sha256"]


def test_its_cases_are_table_ii_under_the_papers_friction_rule() -> None:
    cases = preset()["cases"]
    assert len(cases) == 5
    for n, spec in enumerate(cases, start=1):
        info = idlearn.case(spec)
        shipped = idlearn.case(n)
        assert info["name"] == shipped["name"] == f"case{n}"
        np.testing.assert_equal(info["payload"], shipped["payload"])
        np.testing.assert_equal(info["events"], shipped["events"])
        assert info["controller_knows_payload"] == shipped["controller_knows_payload"]
        assert np.array_equal(info["damping"], shipped["damping"])
        if shipped["friction"].any():
            # the rule max(threshold, |tau|/3), with the threshold nearest the paper's case 3
            assert info["friction_model"] == "paper", spec
            assert not info["friction"].any(), spec
        else:
            assert info["origin"] == shipped["origin"], spec


def test_the_callers_arguments_win_over_the_preset() -> None:
    report = idlearn.bench(
        cases=[2],
        controllers=["learned"],
        trajectories=1,
        preset="paper",
        offset_rate=0.002,
        hold_joints=[5],
    )
    assert [c["case"] for c in report.summary["cases"]] == ["case2"]
    assert report.summary["parameters"]["offset_rate"] == 0.002
    assert report.summary["parameters"]["net_input"] == "desired"
    assert report.summary["hold_joints"] == [5]


def test_an_unknown_preset_is_refused_naming_those_there_are() -> None:
    with pytest.raises(idlearn.InputError, match=r"unknown preset `nope`.*available: paper"):
        idlearn.bench(cases=[1], trajectories=1, preset="nope")


def test_a_preset_for_another_robot_is_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.toml"
    other.write_text(PRESET.read_text().replace('robot = "ur5"', 'robot = "panda"'))
    with pytest.raises(idlearn.InputError, match="for the robot `panda`, not `ur5`"):
        idlearn.bench(cases=[1], trajectories=1, preset=str(other))
    bad = tmp_path / "bad.toml"
    bad.write_text(PRESET.read_text().replace("polyak_c = 0.0", "polyak_k = 0.0"))
    with pytest.raises(idlearn.InputError, match="polyak_k"):
        idlearn.bench(cases=[1], trajectories=1, preset=str(bad))
