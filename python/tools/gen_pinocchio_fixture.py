"""Reference values from Pinocchio for the Rust dynamics crate's cross-check test.

Computes, with Pinocchio (``pin``, a test-only dependency) at seeded random states, RNEA, CRBA,
ABA, the tool's world-aligned Jacobian and forward kinematics (every moving body's pose and the
tool pose) on the project's UR5 URDF and on randomly generated URDF trees: serial chains of
8 moving joints and one branching tree, with random joint origins (xyz and rpy), random unit
axes (some along a coordinate axis), revolute, continuous and prismatic joints, fixed joints in
between (merged by both libraries into the moving ancestor), a moving link whose mass comes only
from a fixed child, and random valid inertias (full tensors with a rotated inertial frame).
The generated URDF text is stored in the fixture, so the Rust test builds its model from the
very same bytes.

Spatial quantities are converted to the Rust crate's conventions: Jacobian rows
``[angular; linear]`` (Pinocchio's are ``[linear; angular]``), rotations row-major, and values
keyed by joint name so that no joint ordering is assumed. Continuous joints, which Pinocchio
parametrises by ``(cos q, sin q)``, are fed the angle's cosine and sine.

Generate (from the repository root)::

    .venv/bin/python python/tools/gen_pinocchio_fixture.py \
        > crates/dynamics/tests/fixtures/pinocchio.json
"""

import json
import math
import sys

import numpy as np
import pinocchio as pin

SEED = 20240611
STATES = 5
UR5 = "assets/ur5/ur5.urdf"


def num(x: float) -> str:
    return repr(float(x))


def vec(v) -> str:
    return " ".join(num(x) for x in v)


def random_inertial(rng: np.random.Generator) -> str:
    mass = rng.uniform(0.3, 4.0)
    a, b, c = rng.uniform(0.02, 0.4, size=3)
    principal = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * mass / 12.0
    rot = pin.rpy.rpyToMatrix(*rng.uniform(-math.pi, math.pi, size=3))
    tensor = rot @ principal @ rot.T
    com = rng.uniform(-0.2, 0.2, size=3)
    rpy = rng.uniform(-math.pi, math.pi, size=3)
    return (
        f'<inertial><origin xyz="{vec(com)}" rpy="{vec(rpy)}"/><mass value="{num(mass)}"/>'
        f'<inertia ixx="{num(tensor[0, 0])}" ixy="{num(tensor[0, 1])}" '
        f'ixz="{num(tensor[0, 2])}" iyy="{num(tensor[1, 1])}" iyz="{num(tensor[1, 2])}" '
        f'izz="{num(tensor[2, 2])}"/></inertial>'
    )


def random_axis(rng: np.random.Generator) -> np.ndarray:
    pick = rng.integers(0, 5)
    if pick < 3:
        return np.eye(3)[pick]
    if pick == 3:
        return -np.eye(3)[2]
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_urdf(rng: np.random.Generator, name: str, moving: int, branching: bool) -> str:
    """A random tree: `moving` 1-DoF joints, a fixed joint after every third one."""
    links = ['<link name="world"/>']
    joints = []
    moving_links = []
    parent = "world"
    count = 0
    for i in range(moving):
        if branching and moving_links and rng.uniform() < 0.4:
            parent = moving_links[rng.integers(0, len(moving_links))]
        kind = ["revolute", "revolute", "continuous", "prismatic"][rng.integers(0, 4)]
        child = f"link_{i}"
        xyz = rng.uniform(-0.4, 0.4, size=3)
        rpy = rng.uniform(-math.pi, math.pi, size=3)
        limit = (
            '<limit lower="-3" upper="3" effort="100" velocity="5"/>'
            if kind != "continuous"
            else '<limit effort="100" velocity="5"/>'
        )
        joints.append(
            f'<joint name="joint_{i}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>'
            f'<axis xyz="{vec(random_axis(rng))}"/>{limit}</joint>'
        )
        # link_2's mass comes only from a fixed child
        inertial = "" if i == 2 else random_inertial(rng)
        links.append(f'<link name="{child}">{inertial}</link>')
        moving_links.append(child)
        parent = child
        if i % 3 == 2:
            fixed = f"fixed_{count}"
            count += 1
            joints.append(
                f'<joint name="{fixed}_joint" type="fixed"><parent link="{child}"/>'
                f'<child link="{fixed}"/><origin xyz="{vec(rng.uniform(-0.3, 0.3, 3))}" '
                f'rpy="{vec(rng.uniform(-math.pi, math.pi, 3))}"/></joint>'
            )
            links.append(f'<link name="{fixed}">{random_inertial(rng)}</link>')
            parent = fixed
    joints.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="{vec(rng.uniform(-0.2, 0.2, 3))}" '
        f'rpy="{vec(rng.uniform(-math.pi, math.pi, 3))}"/></joint>'
    )
    links.append('<link name="tool"/>')
    return f'<robot name="{name}">\n' + "\n".join(links + joints) + "\n</robot>\n"


def pose(m: pin.SE3) -> dict:
    return {"rotation": m.rotation.tolist(), "translation": m.translation.tolist()}


def states(model: pin.Model, urdf: str, tool: str, rng: np.random.Generator) -> list:
    data = model.createData()
    tool_id = model.getFrameId(tool)
    joints = range(1, model.njoints)
    names = [model.names[j] for j in joints]
    index_v = {n: model.idx_vs[j] for n, j in zip(names, joints, strict=True)}

    def by_name(v: np.ndarray) -> dict[str, float]:
        return {n: float(v[index_v[n]]) for n in names}

    out = []
    for _ in range(STATES):
        angle = rng.uniform(-math.pi, math.pi, size=model.nv)
        qd = rng.uniform(-2.0, 2.0, size=model.nv)
        qdd = rng.uniform(-5.0, 5.0, size=model.nv)
        tau_in = rng.uniform(-20.0, 20.0, size=model.nv)
        q = np.zeros(model.nq)
        for j in joints:
            iq, iv = model.idx_qs[j], model.idx_vs[j]
            if model.nqs[j] == 2:
                q[iq : iq + 2] = [math.cos(angle[iv]), math.sin(angle[iv])]
            else:
                q[iq] = angle[iv]
        tau = pin.rnea(model, data, q, qd, qdd).copy()
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        aba = pin.aba(model, data, q, qd, tau_in).copy()
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.computeFrameJacobian(model, data, q, tool_id, pin.LOCAL_WORLD_ALIGNED)
        jac = np.vstack([jac[3:], jac[:3]])
        out.append(
            {
                "q": by_name(angle),
                "qd": by_name(qd),
                "qdd": by_name(qdd),
                "tau": by_name(tau),
                "tau_in": by_name(tau_in),
                "aba_qdd": by_name(aba),
                "mass_matrix": {
                    a: {b: float(mass[index_v[a], index_v[b]]) for b in names} for a in names
                },
                "tool_jacobian": {n: jac[:, index_v[n]].tolist() for n in names},
                "world_from_body": {
                    n: pose(data.oMi[j]) for n, j in zip(names, joints, strict=True)
                },
                "world_from_tool": pose(data.oMf[tool_id]),
            }
        )
    return out


def main() -> None:
    rng = np.random.default_rng(SEED)
    with open(UR5) as f:
        cases = [("ur5", f.read(), "tool0")]
    cases += [(f"chain_{k}", random_urdf(rng, f"chain_{k}", 8, False), "tool") for k in range(2)]
    cases.append(("tree", random_urdf(rng, "tree", 10, True), "tool"))
    models = []
    for name, urdf, tool in cases:
        model = pin.buildModelFromXML(urdf)
        models.append(
            {"name": name, "urdf": urdf, "tool": tool, "states": states(model, urdf, tool, rng)}
        )
    json.dump(
        {
            "generator": "python/tools/gen_pinocchio_fixture.py",
            "pinocchio": pin.__version__,
            "seed": SEED,
            "models": models,
        },
        sys.stdout,
        indent=1,
    )
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
