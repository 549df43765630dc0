"""Write ``assets/robots/panda/panda.urdf``: the Franka Emika Panda with its hand, as
example-robot-data 6.0.0 ships it (``robots/panda_description/urdf/panda.urdf``, from
franka_ros, Apache-2.0, licence copied beside it), with every mesh-geometry ``<visual>`` and
``<collision>`` removed (the primitive boxes of the fingers stay). Joints, inertias, limits
and the fingers' ``<mimic>`` are untouched; nothing else is edited.

Usage (from the repository root, with the wheel's files unpacked or the package installed):
``python3 python/tools/gen_panda_urdf.py PATH/TO/panda.urdf > assets/robots/panda/panda.urdf``
"""

import sys
import xml.etree.ElementTree as ET


def main() -> None:
    tree = ET.parse(sys.argv[1])
    for link in tree.getroot().iter("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                if element.find("geometry/mesh") is not None:
                    link.remove(element)
    ET.indent(tree, space="  ")
    sys.stdout.write("<?xml version=\"1.0\"?>\n<!-- The Franka Emika Panda with its hand, from "
                     "example-robot-data 6.0.0 (franka_ros, Apache-2.0, see LICENSE), mesh "
                     "geometry removed by python/tools/gen_panda_urdf.py. -->\n")
    sys.stdout.write(ET.tostring(tree.getroot(), encoding="unicode") + "\n")


if __name__ == "__main__":
    main()
