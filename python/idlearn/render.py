"""One RGB frame of the arm, drawn with matplotlib's Agg backend (no display needed): the chain
of link origins, the desired tool path, and the tool's desired and actual positions, on equal
axis scales so the arm is not distorted."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

_F64 = npt.NDArray[np.float64]

SIZE_PX = 480


def render_arm(
    link_origins: _F64, path: _F64, p_desired: _F64, p_actual: _F64, time: float
) -> npt.NDArray[np.uint8]:
    """``(SIZE_PX, SIZE_PX, 3)`` uint8: the link origins ``(n, 3)`` joined base to tool, the
    desired tool path ``(m, 3)``, and the desired and actual tool positions ``(3,)`` (m)."""
    dpi = 96
    fig = Figure(figsize=(SIZE_PX / dpi, SIZE_PX / dpi), dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    chain = np.vstack([np.zeros(3), link_origins])
    ax.plot(*chain.T, "-o", color="tab:gray", lw=3, ms=4)
    ax.plot(*path.T, "--", color="tab:blue", lw=1, label="desired path")
    ax.scatter(*p_desired, color="tab:blue", s=30, label="desired tool")
    ax.scatter(*p_actual, color="tab:red", s=30, label="tool")
    # equal scales on all three axes, centred on the arm and its path
    points = np.vstack([chain, path])
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = max(float(np.ptp(points, axis=0).max()) / 2, 0.1)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(centre[2] - half, -0.1), max(centre[2] - half, -0.1) + 2 * half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"t = {time:.2f} s")
    ax.legend(loc="upper left", fontsize=7)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="rgba", dpi=dpi)
    rgba = np.frombuffer(buffer.getvalue(), dtype=np.uint8).reshape(SIZE_PX, SIZE_PX, 4)
    return np.ascontiguousarray(rgba[:, :, :3])
