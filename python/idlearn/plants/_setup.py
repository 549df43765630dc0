"""What every engine's plant reads from the door's context, checked once: the control period,
the joint effects, the plant's bodies, and the engine options resolved against their table."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ._urdf import Inertial

_F64 = npt.NDArray[np.float64]

#: The gravity of idlearn's models (m/s², world frame), for a context that names none.
GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class Option:
    """One engine option: the value that makes the engine the exact multibody idlearn's Rapier
    plant is, the engine's own default (as a user who loads the URDF meets it), and what it
    does. ``choices`` lists the accepted values, ``None`` for a number >= 0 (or ``None`` where
    that is a value: the context's)."""

    exact: Any
    default: Any
    doc: str
    choices: tuple[Any, ...] | None = None


def resolve_options(
    engine: str, given: Mapping[str, Any], table: Mapping[str, Option]
) -> dict[str, Any]:
    """Every option's value: ``loading`` (``"exact"``, the default, or ``"default"``) picks one
    column of ``table`` for all, and an option given by name overrides it. ``ValueError`` names
    the valid options or values."""
    unknown = sorted(set(given) - set(table) - {"loading"})
    if unknown:
        raise ValueError(
            f"unknown {engine} option(s) {unknown}; valid: {['loading', *sorted(table)]}"
        )
    loading = given.get("loading", "exact")
    if loading not in ("exact", "default"):
        raise ValueError(f"{engine} option loading = {loading!r}: valid are 'exact' and 'default'")
    values: dict[str, Any] = {}
    for name, option in table.items():
        value = given.get(name, option.exact if loading == "exact" else option.default)
        if option.choices is not None:
            if value not in option.choices:
                raise ValueError(
                    f"{engine} option {name} = {value!r}: valid are {list(option.choices)}"
                )
        elif value is None and option.exact is None:
            pass
        elif isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0:
            raise ValueError(f"{engine} option {name} = {value!r}: a number >= 0 is expected")
        values[name] = value
    return values


def options_doc(table: Mapping[str, Option]) -> str:
    """The options as a table for a docstring: name, exact value, default value, what it does."""
    rows = [
        f"- ``{n}``: exact ``{o.exact!r}``, default ``{o.default!r}``: {o.doc}"
        for n, o in table.items()
    ]
    return "\n".join(rows)


@dataclass(frozen=True)
class Setup:
    """The door's context, checked: every vector is float64 ``(nq,)`` in ``joint_names``'s
    order."""

    urdf: str
    tool_frame: str
    joint_names: list[str]
    dt: float
    substeps: int
    friction: _F64
    friction_model: str
    damping: _F64
    armature: _F64
    stribeck_excess: _F64 | None
    stribeck_velocity: _F64 | None
    bodies: list[dict[str, Any]]
    locked: dict[str, float]
    gravity: _F64
    options: Mapping[str, Any]

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    @property
    def varying_friction(self) -> bool:
        """Whether the friction bound changes from step to step (the paper's rule, Stribeck)."""
        return self.friction_model == "paper" or self.stribeck_excess is not None

    def friction_bound(self, tau: _F64, qd: _F64) -> _F64:
        """Each joint's friction bound for a step that applies ``tau`` from speed ``qd``: the
        Coulomb value, or the paper's ``max(threshold, |tau|/3)``, plus the Stribeck rise
        ``F_s·exp(−(qd/v_s)²)`` where configured; as idlearn's Rapier plant computes it."""
        bound = self.friction
        if self.friction_model == "paper":
            bound = np.maximum(bound, np.abs(tau) / 3.0)
        if self.stribeck_excess is not None and self.stribeck_velocity is not None:
            bound = bound + self.stribeck_excess * np.exp(-((qd / self.stribeck_velocity) ** 2))
        return bound


def _vector(context: Mapping[str, Any], key: str, nq: int) -> _F64:
    value = np.asarray(context[key], dtype=float)
    if value.shape != (nq,) or not np.all(np.isfinite(value)) or np.any(value < 0):
        raise ValueError(f"context {key!r} must be {nq} finite values >= 0, got {context[key]!r}")
    return value


def read_context(context: Mapping[str, Any]) -> Setup:
    """The context checked; ``ValueError`` names a missing or malformed key."""
    required = [
        *("urdf", "tool_frame", "joint_names", "dt", "substeps", "friction"),
        *("friction_model", "damping", "armature", "stribeck", "bodies"),
    ]
    missing = [key for key in required if key not in context]
    if missing:
        raise ValueError(f"the plant context lacks {missing}")
    joint_names = [str(name) for name in context["joint_names"]]
    nq = len(joint_names)
    dt, substeps = float(context["dt"]), context["substeps"]
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"context 'dt' must be > 0, got {context['dt']!r}")
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise ValueError(f"context 'substeps' must be an integer >= 1, got {substeps!r}")
    if context["friction_model"] not in ("coulomb", "paper"):
        raise ValueError(
            f"context 'friction_model' is {context['friction_model']!r}: 'coulomb' or 'paper'"
        )
    stribeck = context["stribeck"]
    excess = velocity = None
    if stribeck is not None:
        if len(stribeck) != nq:
            raise ValueError(f"context 'stribeck' has {len(stribeck)} entries for {nq} joints")
        excess = np.array([float(s["static_excess"]) for s in stribeck])
        velocity = np.array([float(s["velocity"]) for s in stribeck])
        if np.any(excess < 0) or not np.all(velocity > 0):
            raise ValueError("context 'stribeck': static_excess >= 0 and velocity > 0 expected")
        if not np.any(excess > 0):
            excess = velocity = None
    gravity = np.asarray(context.get("gravity", GRAVITY), dtype=float)
    if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
        raise ValueError(f"context 'gravity' must be 3 finite values, got {context['gravity']!r}")
    return Setup(
        urdf=str(context["urdf"]),
        tool_frame=str(context["tool_frame"]),
        joint_names=joint_names,
        dt=dt,
        substeps=substeps,
        friction=_vector(context, "friction", nq),
        friction_model=str(context["friction_model"]),
        damping=_vector(context, "damping", nq),
        armature=_vector(context, "armature", nq),
        stribeck_excess=excess,
        stribeck_velocity=velocity,
        bodies=list(context["bodies"]),
        locked={str(k): float(v) for k, v in dict(context.get("locked") or {}).items()},
        gravity=gravity,
        options=dict(context.get("options") or {}),
    )


def payload_inertial(mass: float, com: npt.ArrayLike, inertia: npt.ArrayLike) -> Inertial:
    """The payload checked: mass >= 0, com (3,), a symmetric positive semi-definite inertia
    (3, 3), all finite; mass 0 is no payload."""
    mass = float(mass)
    com_in_tool = np.asarray(com, dtype=float)
    inertia_at_com = np.asarray(inertia, dtype=float)
    if not (np.isfinite(mass) and mass >= 0):
        raise ValueError(f"payload mass must be finite and >= 0, got {mass!r}")
    if com_in_tool.shape != (3,) or inertia_at_com.shape != (3, 3):
        raise ValueError("payload com must be (3,) and inertia (3, 3)")
    if not (np.all(np.isfinite(com_in_tool)) and np.all(np.isfinite(inertia_at_com))):
        raise ValueError("payload com and inertia must be finite")
    if not np.allclose(inertia_at_com, inertia_at_com.T, rtol=0, atol=1e-12) or (
        np.linalg.eigvalsh(inertia_at_com).min() < -1e-12
    ):
        raise ValueError("payload inertia must be symmetric positive semi-definite")
    if mass == 0.0:
        return Inertial.zero()
    return Inertial(mass, com_in_tool, inertia_at_com)


def joint_vector(value: npt.ArrayLike, name: str, nq: int) -> _F64:
    """A ``(nq,)`` finite float64 state or torque vector; ``ValueError`` otherwise."""
    vector = np.asarray(value, dtype=float)
    if vector.shape != (nq,) or not np.all(np.isfinite(vector)):
        raise ValueError(f"{name} must be {nq} finite values, got shape {vector.shape}")
    return vector
