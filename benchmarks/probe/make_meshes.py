"""Write the probe's two meshes: an 8 mm peg with a 0.5 mm chamfer (STL) and a plate with
an 8.06 mm hole (OBJ), 256 sections each, centred as the scene's shapes are.

    python benchmarks/probe/make_meshes.py
"""

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent

radius, height, chamfer = 4.0, 30.0, 0.5
profile = np.array(
    [
        [0, -height / 2],
        [radius - chamfer, -height / 2],
        [radius, -height / 2 + chamfer],
        [radius, height / 2],
        [0, height / 2],
    ]
)
trimesh.creation.revolve(profile, sections=256).export(HERE / "peg.stl")
trimesh.creation.annulus(r_min=4.03, r_max=30, height=20, sections=256).export(HERE / "plate.obj")
