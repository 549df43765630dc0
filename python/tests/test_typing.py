"""The shipped type stubs agree with the built native module (stubtest fails on any difference
in names, signatures or defaults), and the package type-checks under mypy --strict."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import mypy  # noqa: F401  (the stub and strict checks below run it)
import pytest

import idlearn

PACKAGE = Path(idlearn.__file__).parent


def test_stubtest_finds_no_difference() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "idlearn._native"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_package_passes_mypy_strict(request: pytest.FixtureRequest) -> None:
    files = [
        str(PACKAGE / f)
        for f in (
            "__init__.py",
            "__main__.py",
            "_native.pyi",
            "_workers.py",
            "env.py",
            "plots.py",
            "render.py",
        )
    ]
    files += [str(p) for p in sorted((PACKAGE / "sweep").glob("*.py"))]
    files += [str(p) for p in sorted((PACKAGE / "plants").glob("*.py"))]
    cache = request.config.cache.mkdir("mypy") if request.config.cache else None
    cache_args = ["--cache-dir", str(cache)] if cache else ["--no-incremental"]
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", *cache_args, *files],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
