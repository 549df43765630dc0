"""Other engines as plants behind the plant door: PyBullet and MuJoCo, each an optional extra
(``pip install idlearn[pybullet]``, ``idlearn[mujoco]``).

A plant is made once per run by its factory from the door's context and follows
:class:`Plant`'s protocol; :func:`factory` finds an engine's by name, importing the engine only
then. The context (every key given by the door for every run): ``urdf`` (the robot's URDF
text), ``tool_frame`` (the link the payload and the tool metrics refer to), ``joint_names``
(the controlled joints, the order of every vector), ``dt`` and ``substeps`` (control period,
s, and the plant's substeps in it), ``friction`` (Coulomb friction per joint, N·m, or the
threshold of the paper's rule), ``friction_model`` (``"coulomb"`` or ``"paper"``:
``max(threshold, |tau|/3)``), ``damping`` (N·m·s/rad), ``armature`` (kg·m²), ``stribeck``
(``None`` or one ``{"static_excess", "velocity"}`` per joint), ``bodies`` (one
``{"link", "mass", "com", "inertia"}`` per moving body in model order, in its link frame, the
inertia about the com: the plant's inertial parameters), ``options`` (the engine's options,
checked by the plant), ``case``, ``seed``, ``trajectory``; optional: ``locked`` (the position
of each movable joint that is not controlled) and ``gravity`` (m/s², world frame, default
``(0, 0, -9.81)``). An effect an engine cannot apply is refused with a ``ValueError`` naming
it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]

#: Each plant's name and the extra that installs its engine.
PLANTS: dict[str, str] = {"pybullet": "pybullet", "mujoco": "mujoco"}


class Plant(Protocol):
    """What the plant door calls."""

    def reset(self, q: _F64, qd: _F64, /) -> None:
        """Puts the arm at ``(q, qd)`` (each ``(nq,)``)."""

    def set_payload(self, mass: float, com: _F64, inertia: _F64, /) -> None:
        """A rigid payload fixed to the tool frame (com ``(3,)`` and inertia ``(3, 3)`` about it,
        in the tool frame), replacing the previous one; mass 0 removes it."""

    def step(self, tau: _F64, /) -> tuple[_F64, _F64]:
        """Holds ``tau`` (``(nq,)``, N·m, clamped by the door) over one control period and
        returns ``(q, qd)`` after it, float64 ``(nq,)`` each."""


def factory(name: str) -> Callable[[Mapping[str, Any]], Plant]:
    """The plant factory of engine ``name`` (one of :data:`PLANTS`): ``ValueError`` for an
    unknown name, ``ImportError`` naming the extra for an engine that is not installed."""
    if name not in PLANTS:
        raise ValueError(f"unknown plant {name!r}; plants: {sorted(PLANTS)}")
    module = importlib.import_module(f"{__name__}.{name}")
    make: Callable[[Mapping[str, Any]], Plant] = module.make
    return make
