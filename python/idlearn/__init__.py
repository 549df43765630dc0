"""idlearn: combined online and offline inverse dynamics learning for a UR5.

The robot model and its rigid-body algorithms (:class:`Model`), the Rapier plant
(:class:`Plant`), trajectories (:class:`Quintic`), the paper's controllers and ablations
(:class:`Controller`), single closed-loop runs (:func:`run_case`) and the benchmark
(:func:`bench`) are implemented in Rust; this package re-exports them from the private native
module ``idlearn._native``. Optional parts: ``idlearn.env`` (Gymnasium), ``idlearn.plots``
(matplotlib) and ``idlearn.training`` (PyTorch).

Joint-space arrays are ``(nq,)`` float64 in the URDF chain order (``Model.joint_names``);
spatial vectors are ``[angular; linear]``; poses are 4x4 homogeneous matrices in the world frame.
"""

from __future__ import annotations

from . import _native
from ._native import *  # noqa: F403  (every public name of the package is the native module's)

__all__: list[str] = []
__all__ += _native.__all__
