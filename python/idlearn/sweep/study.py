"""A study: which benchmark runs a parameter study makes, as plain data.

A study is a TOML file or a dict with the keys below; every parameter name and value is checked
by the same Rust type that checks ``idlearn bench``'s flags (:func:`idlearn.parameters_toml`),
before any work::

    name = "learning rate x offset gain"
    cases = [1, 2, 3, 4, 5]            # as idlearn bench --cases: numbers, names, paths
    controllers = ["learned"]
    trajectories = 10                  # per case and seed
    seeds = [1]                        # tune on seed 1, report on seed 0
    threads = 1                        # worker threads of each task
    # robot = "ur10"                   # as idlearn --robot: a name or a robot file (the UR5)
    # realism = "ur5"                  # as idlearn bench --realism: the arm the runs meet
    # weights = "path/to.safetensors"  # default: the robot's shipped model
    # hold_joints = [5]                # default: wrist 3, as idlearn bench

    [params]                           # fixed values over the defaults
    window = 200

    [grid]                             # every combination, in this order
    learning_rate = [1e-3, 2e-3]
    offset_rate = [0.1, 0.3]

``configurations = [{...}, ...]`` lists configurations instead of a grid (one of the two, or
neither for the defaults alone). Parameters left out take the robot's defaults
(:func:`idlearn.default_parameters` of ``robot``), as ``idlearn --robot R bench`` does, and on
a ``realism`` profile the profile's, those of the study's controller where the profile gives
it a table of its own (``[params.observer]``); a study of several controllers on a profile that
gives them different parameters is refused, since each configuration sets every parameter of
every controller: tune one controller per study.
``[search]`` describes a Ray Tune search (:func:`idlearn.sweep.tune`).

The study expands into *chunks*, one per (configuration, case, seed), in a fixed order: a chunk
is one ``idlearn.bench`` call over that case's trajectories, and the unit of parallel work,
of streaming results and of resuming.
"""

from __future__ import annotations

import itertools
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from .. import _native

KEYS = frozenset(
    {
        "name",
        "cases",
        "controllers",
        "trajectories",
        "seeds",
        "threads",
        "robot",
        "realism",
        "weights",
        "hold_joints",
        "params",
        "grid",
        "configurations",
        "search",
    }
)
CaseSpec = int | str


@dataclass(frozen=True)
class Chunk:
    """One task of a study: ``idlearn.bench`` on one case and seed with one configuration."""

    index: int
    configuration: int
    case: CaseSpec
    seed: int

    @property
    def key(self) -> str:
        """The chunk's file name stem, unique within the study and stable across runs."""
        case = str(self.case).replace("/", "_").replace(".toml", "")
        return f"{self.index:05d}-c{self.configuration:03d}-{case}-s{self.seed}"


@dataclass(frozen=True)
class Study:
    """A parameter study: the benchmark runs of every configuration × case × seed."""

    name: str
    cases: tuple[CaseSpec, ...]
    controllers: tuple[str, ...]
    trajectories: int
    seeds: tuple[int, ...]
    threads: int = 1
    robot: str | None = None
    realism: str | None = None
    weights: str | None = None
    hold_joints: tuple[int, ...] | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    grid: Mapping[str, Sequence[Any]] = field(default_factory=dict)
    configurations_list: tuple[Mapping[str, Any], ...] = ()
    search: Mapping[str, Any] = field(default_factory=dict)

    def configurations(self) -> list[dict[str, Any]]:
        """Every configuration: the fixed ``params`` under each grid point (last grid key
        varying fastest) or listed configuration, over the robot's defaults; each a full
        parameter dict."""
        defaults = self.defaults()
        if self.grid:
            names = list(self.grid)
            points = [
                dict(zip(names, values, strict=True))
                for values in itertools.product(*(self.grid[n] for n in names))
            ]
        elif self.configurations_list:
            points = [dict(c) for c in self.configurations_list]
        else:
            points = [{}]
        return [{**defaults, **self.params, **point} for point in points]

    def defaults(self) -> dict[str, Any]:
        """The parameters the study's controllers run with before its own: the robot's, under
        the realism profile's for the study's controller (see the module docs)."""
        if self.realism is None:
            return dict(_native.default_parameters(self.robot))
        each = [
            dict(_native.default_parameters(self.robot, realism=self.realism, controller=c))
            for c in self.controllers
        ]
        if any(d != each[0] for d in each):
            raise _error(
                f"the profile `{self.realism}` gives the controllers {list(self.controllers)} "
                "different parameters, which one configuration cannot keep: one controller "
                "per study"
            )
        return each[0]

    def chunks(self) -> list[Chunk]:
        """Every chunk, configuration-major, then case, then seed."""
        combos = itertools.product(range(len(self.configurations())), self.cases, self.seeds)
        return [Chunk(i, c, case, seed) for i, (c, case, seed) in enumerate(combos)]

    def bench_kwargs(self, configuration: Mapping[str, Any]) -> dict[str, Any]:
        """The ``idlearn.bench`` keywords every chunk of ``configuration`` shares."""
        kwargs: dict[str, Any] = {
            "controllers": list(self.controllers),
            "trajectories": self.trajectories,
            "threads": self.threads,
            **configuration,
        }
        if self.robot is not None:
            kwargs["robot"] = self.robot
        if self.realism is not None:
            kwargs["realism"] = self.realism
        if self.weights is not None:
            kwargs["weights"] = self.weights
        if self.hold_joints is not None:
            kwargs["hold_joints"] = list(self.hold_joints)
        return kwargs

    def to_dict(self) -> dict[str, Any]:
        """The study as :func:`load_study` reads it."""
        out: dict[str, Any] = {
            "name": self.name,
            "cases": list(self.cases),
            "controllers": list(self.controllers),
            "trajectories": self.trajectories,
            "seeds": list(self.seeds),
            "threads": self.threads,
        }
        if self.robot is not None:
            out["robot"] = self.robot
        if self.realism is not None:
            out["realism"] = self.realism
        if self.weights is not None:
            out["weights"] = self.weights
        if self.hold_joints is not None:
            out["hold_joints"] = list(self.hold_joints)
        for key, value in (
            ("params", dict(self.params)),
            ("grid", {k: list(v) for k, v in self.grid.items()}),
            ("configurations", [dict(c) for c in self.configurations_list]),
            ("search", dict(self.search)),
        ):
            if value:
                out[key] = value
        return out


def _error(message: str) -> Exception:
    return _native.InputError(f"study: {message}")


def _int_list(value: Any, key: str) -> tuple[int, ...]:
    if (
        isinstance(value, bool)
        or not isinstance(value, list)
        or not value
        or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in value)
    ):
        raise _error(f"`{key}` must be a non-empty list of integers >= 0, not {value!r}")
    return tuple(value)


def load_study(source: Mapping[str, Any] | str | PathLike[str]) -> Study:
    """The study a dict or a TOML file describes, checked: unknown keys, empty lists, unknown
    controllers and every parameter value (by the Rust parameter type) raise
    :class:`idlearn.InputError` (an unknown parameter name a ``TypeError``), before any run."""
    if isinstance(source, Mapping):
        data = dict(source)
    else:
        path = Path(source)
        try:
            data = tomllib.loads(path.read_text())
        except OSError as err:
            raise _error(f"cannot read {path}: {err}") from None
        except tomllib.TOMLDecodeError as err:
            raise _error(f"{path}: {err}") from None
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise _error(f"unknown keys {unknown} (the keys are {sorted(KEYS)})")
    cases = data.get("cases", [1, 2, 3, 4, 5])
    if (
        not isinstance(cases, list)
        or not cases
        or not all(isinstance(c, (int, str)) and not isinstance(c, bool) for c in cases)
    ):
        raise _error(f"`cases` must be a non-empty list of case numbers or names, not {cases!r}")
    controllers = data.get("controllers", ["backstepping", "learned"])
    if not isinstance(controllers, list) or not controllers:
        raise _error(f"`controllers` must be a non-empty list, not {controllers!r}")
    for name in controllers:
        if name not in _native.CONTROLLERS:
            raise _error(
                f"unknown controller `{name}` (expected one of {', '.join(_native.CONTROLLERS)})"
            )
    trajectories = data.get("trajectories", 50)
    threads = data.get("threads", 1)
    for key, value in (("trajectories", trajectories), ("threads", threads)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise _error(f"`{key}` must be an integer >= 1, not {value!r}")
    grid = data.get("grid", {})
    listed = data.get("configurations", [])
    if grid and listed:
        raise _error("give `grid` or `configurations`, not both")
    if not isinstance(grid, dict) or not all(isinstance(v, list) and v for v in grid.values()):
        raise _error("`grid` must map parameter names to non-empty lists of values")
    if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
        raise _error("`configurations` must be a list of tables of parameters")
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise _error("`params` must be a table of parameters")
    hold = data.get("hold_joints")
    study = Study(
        name=str(data.get("name", "study")),
        cases=tuple(cases),
        controllers=tuple(controllers),
        trajectories=trajectories,
        seeds=_int_list(data.get("seeds", [0]), "seeds"),
        threads=threads,
        robot=None if data.get("robot") is None else str(data["robot"]),
        realism=None if data.get("realism") is None else str(data["realism"]),
        weights=None if data.get("weights") is None else str(data["weights"]),
        hold_joints=None if hold is None else tuple(hold),
        params=params,
        grid=grid,
        configurations_list=tuple(listed),
        search=data.get("search", {}),
    )
    for configuration in study.configurations():
        _native.parameters_toml(**configuration)  # the ranges and types, by the Rust type
    return study
