"""Write a robot's URDF into ``assets/robots/`` from example-robot-data 6.0.0 (PyPI, which the
test references would otherwise need as a 131 MB wheel of meshes): every mesh-geometry
``<visual>`` and ``<collision>`` is removed (primitive shapes stay), and a comment naming the
source goes on top. Joints, inertias, limits, ``<mimic>`` and everything else are untouched.

Usage (from the repository root, the wheel unpacked)::

    python3 python/tools/strip_urdf_meshes.py SOURCE.urdf "SOURCE NOTE" \
        > assets/robots/NAME/NAME.urdf

The shipped files:
- ``panda/panda.urdf``: ``robots/panda_description/urdf/panda.urdf``, note "The Franka Emika
  Panda with its hand, from example-robot-data 6.0.0 (franka_ros, Apache-2.0, see LICENSE)";
- ``ur10/ur10.urdf``: ``robots/ur_description/urdf/ur10_robot.urdf``, note "The Universal Robots
  UR10, from example-robot-data 6.0.0 (ros-industrial universal_robot, BSD, see LICENSE)".
"""

import sys
import xml.etree.ElementTree as ET


def main() -> None:
    source, note = sys.argv[1], sys.argv[2]
    tree = ET.parse(source)
    for link in tree.getroot().iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                if element.find("geometry/mesh") is not None:
                    link.remove(element)
    ET.indent(tree, space="  ")
    sys.stdout.write(
        f'<?xml version="1.0"?>\n<!-- {note}; mesh geometry removed by '
        "python/tools/strip_urdf_meshes.py. -->\n"
    )
    sys.stdout.write(ET.tostring(tree.getroot(), encoding="unicode") + "\n")


if __name__ == "__main__":
    main()
