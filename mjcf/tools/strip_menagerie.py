"""Copy MuJoCo Menagerie arms without their meshes, for the tests (which must not need the network).

    python mjcf/tools/strip_menagerie.py MENAGERIE_CHECKOUT mjcf/menagerie kinova_gen3/gen3.xml ...

Each model file is copied as text with every ``<mesh>``, ``<texture>`` and mesh-bearing ``<geom>`` removed
(and materials' textures), so that it compiles without the assets. The copy is kept only if its compiled
masses, centres of mass, inertias, frames, joints and actuators equal the original's exactly: an arm whose
inertia MuJoCo derives from its meshes is refused, since without them it would be another arm. The folder's
LICENSE is copied beside each model.
"""

from __future__ import annotations

import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

FIELDS = (
    "body_mass", "body_ipos", "body_iquat", "body_inertia", "body_pos", "body_quat", "jnt_axis", "jnt_pos",
    "jnt_range", "dof_armature", "dof_damping", "dof_frictionloss", "actuator_forcerange", "actuator_ctrlrange",
    "actuator_gear", "actuator_gainprm", "actuator_biasprm", "jnt_actfrcrange", "key_qpos",
)  # fmt: skip


def strip(root: ET.Element) -> None:
    """Remove the meshes, textures and the geoms that draw them, in place."""
    for parent in root.iter():
        for child in list(parent):
            if child.tag in ("mesh", "texture", "hfield") or (child.tag == "geom" and "mesh" in child.attrib):
                parent.remove(child)
            elif child.tag == "material":
                child.attrib.pop("texture", None)
            elif child.tag == "compiler":
                for key in ("meshdir", "texturedir", "assetdir"):
                    child.attrib.pop(key, None)


def main(checkout: str, out: str, *models: str) -> int:
    for rel in models:
        source = Path(checkout) / rel
        tree = ET.parse(source)
        strip(tree.getroot())
        target = Path(out) / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        tree.write(target, encoding="unicode")
        a, b = mujoco.MjModel.from_xml_path(str(source)), mujoco.MjModel.from_xml_path(str(target))
        differ = [f for f in FIELDS if not np.array_equal(getattr(a, f), getattr(b, f))]
        if differ:
            target.unlink()
            print(f"{rel}: its dynamics depend on the meshes ({', '.join(differ)}): not copied")
            continue
        shutil.copy(source.parent / "LICENSE", target.parent / "LICENSE")
        print(f"{rel}: {target} ({target.stat().st_size} bytes), dynamics equal")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
