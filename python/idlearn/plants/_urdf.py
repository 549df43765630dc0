"""The robot's URDF rewritten for another engine: the plant's inertial parameters written into
its moving links, the joints the door does not control made fixed, and a payload link on the
tool frame.

Both engines load a URDF; what they need changed is the same:
- meshes cannot be resolved from URDF text alone, and neither engine needs geometry for a
  contact-free arm, so ``<visual>`` goes, and so does every ``<collision>`` unless the caller
  keeps the primitive ones (PyBullet's "inertia from shapes" reads them);
- idlearn's dynamics merge each link rigidly attached to a moving link into that body (parallel
  axes), so a body the door gives is the moving link with its fixed children; it is written
  into the moving link and the fixed children become massless, or, where the caller asks to
  meet an engine's default, keep no ``<inertial>`` where the file gave none;
- a movable joint that is not controlled is held where the door says (``locked``), as the
  dynamics hold it: a fixed joint at ``origin · exp(axis · q)``;
- the payload is its own link, ``PAYLOAD_LINK``, fixed to the tool frame at its origin, so
  that replacing it touches nothing else.

Inertias are written in their principal axes (``rpy`` of the eigenvectors, diagonal
``ixx iyy izz``), which both engines read exactly.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]

#: The name of the link that carries the payload (fixed to the tool frame at its origin).
PAYLOAD_LINK = "idlearn_payload"

_MOVABLE = ("revolute", "continuous", "prismatic")
_PRIMITIVES = ("box", "cylinder", "sphere", "capsule")


@dataclass(frozen=True)
class Inertial:
    """A rigid body's mass (kg), centre of mass (m) and rotational inertia about it (kg·m²),
    both in the frame of the link it belongs to."""

    mass: float
    com: _F64
    inertia: _F64

    @staticmethod
    def zero() -> Inertial:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3)))


def principal_axes(inertia: _F64) -> tuple[_F64, _F64]:
    """The principal moments of a symmetric inertia and the rotation ``frame_from_principal``
    whose columns are the principal axes (a proper rotation, det +1)."""
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def rpy(rotation: _F64) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix: ``R = Rz(yaw)·Ry(pitch)·Rx(roll)``."""
    pitch = float(np.arctan2(-rotation[2, 0], np.hypot(rotation[0, 0], rotation[1, 0])))
    if np.hypot(rotation[0, 0], rotation[1, 0]) < 1e-12:  # gimbal lock: put all in roll
        return float(np.arctan2(-rotation[1, 2], rotation[1, 1])), pitch, 0.0
    roll = float(np.arctan2(rotation[2, 1], rotation[2, 2]))
    yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
    return roll, pitch, yaw


def rotation_of_rpy(r: float, p: float, y: float) -> _F64:
    """``Rz(y)·Ry(p)·Rx(r)``, the URDF convention."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _axis_rotation(axis: _F64, angle: float) -> _F64:
    """Rodrigues' formula: the rotation by ``angle`` about the unit ``axis``."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    rotation: _F64 = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
    return rotation


def _floats(text: str | None, default: tuple[float, ...]) -> _F64:
    return np.array([float(v) for v in text.split()]) if text else np.array(default)


def _origin(element: ET.Element) -> tuple[_F64, _F64]:
    """An element's ``<origin>`` as (translation, rotation)."""
    origin = element.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0))
    r, p, y = _floats(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0))
    return xyz, rotation_of_rpy(r, p, y)


def _set_origin(element: ET.Element, xyz: _F64, rotation: _F64) -> None:
    origin = element.find("origin")
    if origin is None:
        origin = ET.SubElement(element, "origin")
    origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
    origin.set("rpy", " ".join(repr(v) for v in rpy(rotation)))


def _inertial_element(body: Inertial) -> ET.Element:
    moments, axes = principal_axes(np.asarray(body.inertia, dtype=float))
    element = ET.Element("inertial")
    _set_origin(element, np.asarray(body.com, dtype=float), axes)
    ET.SubElement(element, "mass", value=repr(float(body.mass)))
    ET.SubElement(
        element,
        "inertia",
        ixx=repr(float(moments[0])),
        ixy="0",
        ixz="0",
        iyy=repr(float(moments[1])),
        iyz="0",
        izz=repr(float(moments[2])),
    )
    return element


def set_inertial(link: ET.Element, body: Inertial) -> None:
    """Replaces ``link``'s ``<inertial>`` by ``body``'s."""
    for old in link.findall("inertial"):
        link.remove(old)
    link.insert(0, _inertial_element(body))


@dataclass
class Robot:
    """A URDF parsed for rewriting: the tree, its links and joints by name."""

    root: ET.Element
    links: dict[str, ET.Element]
    joints: dict[str, ET.Element]

    def text(self) -> str:
        return ET.tostring(self.root, encoding="unicode")

    def child_joints(self, link: str) -> list[ET.Element]:
        return [j for j in self.joints.values() if _attr(j, "parent", "link") == link]


def _attr(element: ET.Element, child: str, name: str) -> str:
    sub = element.find(child)
    value = sub.get(name) if sub is not None else None
    if value is None:
        raise ValueError(
            f"URDF element <{element.tag} name={element.get('name')!r}> has no {child}"
        )
    return value


def rewrite(
    urdf: str,
    joint_names: list[str],
    bodies: list[dict[str, object]],
    tool_frame: str,
    locked: dict[str, float],
    *,
    keep_primitive_collisions: bool = False,
    empty_links: str = "negligible",
) -> Robot:
    """The URDF with the plant's ``bodies`` (the door's list, in model order) written into the
    moving links, every uncontrolled movable joint fixed at ``locked[name]``, and an empty
    payload link on ``tool_frame``. ``empty_links`` is what a link merged into a moving body
    gets: ``"negligible"`` (mass 0) or ``"unit"`` (no ``<inertial>`` where the file had none,
    for the engine to default; one that had one still becomes massless, since its mass is in
    the body). ``ValueError`` names what does not fit the URDF."""
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as error:
        raise ValueError(f"the URDF does not parse: {error}") from error
    if root.tag != "robot":
        raise ValueError(f"the URDF's root element is <{root.tag}>, not <robot>")
    links = {link.get("name", ""): link for link in root.findall("link")}
    joints = {joint.get("name", ""): joint for joint in root.findall("joint")}
    robot = Robot(root, links, joints)

    for link in links.values():
        for visual in link.findall("visual"):
            link.remove(visual)
        for collision in link.findall("collision"):
            geometry = collision.find("geometry")
            primitive = geometry is not None and any(
                geometry.find(kind) is not None for kind in _PRIMITIVES
            )
            if not (keep_primitive_collisions and primitive):
                link.remove(collision)

    controlled = set(joint_names)
    unknown = [name for name in joint_names if name not in joints]
    if unknown:
        raise ValueError(f"joints {unknown} are not in the URDF (it has {sorted(joints)})")
    for name, joint in joints.items():
        if joint.get("type") not in _MOVABLE or name in controlled:
            continue
        if name not in locked:
            raise ValueError(
                f"joint `{name}` moves in the URDF but is neither controlled nor locked "
                f"(context 'locked' gives {sorted(locked)})"
            )
        _fix(joint, locked[name])

    if len(bodies) != len(joint_names):
        raise ValueError(f"{len(bodies)} bodies for {len(joint_names)} joints")
    for name, body in zip(joint_names, bodies, strict=True):
        moving = _attr(joints[name], "child", "link")
        if body.get("link") != moving:
            raise ValueError(
                f"body {body.get('link')!r} is not the link joint `{name}` moves ({moving!r})"
            )
        set_inertial(
            links[moving],
            Inertial(
                float(body["mass"]),  # type: ignore[arg-type]
                np.asarray(body["com"], dtype=float).reshape(3),
                np.asarray(body["inertia"], dtype=float).reshape(3, 3),
            ),
        )
        for merged in _fixed_descendants(robot, moving):
            link = links[merged]
            if empty_links == "unit" and link.find("inertial") is None:
                continue
            set_inertial(link, Inertial.zero())

    if tool_frame not in links:
        raise ValueError(f"tool frame `{tool_frame}` is not a link of the URDF")
    if PAYLOAD_LINK in links:
        raise ValueError(f"the URDF already has a link named `{PAYLOAD_LINK}`")
    payload = ET.SubElement(root, "link", name=PAYLOAD_LINK)
    set_inertial(payload, Inertial.zero())
    links[PAYLOAD_LINK] = payload
    joint = ET.SubElement(root, "joint", name=f"{PAYLOAD_LINK}_joint", type="fixed")
    ET.SubElement(joint, "parent", link=tool_frame)
    ET.SubElement(joint, "child", link=PAYLOAD_LINK)
    ET.SubElement(joint, "origin", xyz="0 0 0", rpy="0 0 0")
    joints[joint.get("name", "")] = joint
    return robot


def set_payload_inertial(robot: Robot, payload: Inertial) -> None:
    """Writes the payload into the payload link."""
    set_inertial(robot.links[PAYLOAD_LINK], payload)


def _fix(joint: ET.Element, position: float) -> None:
    """Makes a movable joint fixed at ``position``: its origin becomes ``origin · exp(axis·q)``."""
    xyz, rotation = _origin(joint)
    axis_element = joint.find("axis")
    axis = _floats(axis_element.get("xyz") if axis_element is not None else None, (1.0, 0.0, 0.0))
    axis = axis / np.linalg.norm(axis)
    if joint.get("type") == "prismatic":
        xyz = xyz + rotation @ (axis * position)
    else:
        rotation = rotation @ _axis_rotation(axis, position)
    for tag in ("axis", "limit", "mimic", "dynamics", "calibration", "safety_controller"):
        for element in joint.findall(tag):
            joint.remove(element)
    joint.set("type", "fixed")
    _set_origin(joint, xyz, rotation)


def _fixed_descendants(robot: Robot, link: str) -> list[str]:
    """The links attached to ``link`` through fixed joints only (the rest of its body)."""
    found: list[str] = []
    stack = [link]
    while stack:
        for joint in robot.child_joints(stack.pop()):
            if joint.get("type") == "fixed":
                child = _attr(joint, "child", "link")
                found.append(child)
                stack.append(child)
    return found
