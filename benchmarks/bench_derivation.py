"""Deriving a contact configuration from meshes of 10k and 100k triangles (issue 13),
against reading the same STL files with trimesh, alternately in the same run.

A round peg of radius 5 mm, 15 mm into a hole of radius 5.05 mm, each part an STL mesh
of about N triangles (a tessellated cylinder and annulus, every triangle split into
four, or sixteen, coplanar ones, as CAD exports split faces).  The derivation reads
both files, checks them, finds their planar faces and cylinders, refutes an overlap and
pairs the surfaces (``apo_kb.derive_contacts`` on the scene file); the baseline only
reads the two files (``trimesh.load``).  Medians of the repeats, and their ratio.

    python benchmarks/bench_derivation.py            # --repeats N (default 3)
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import trimesh

import apo_kb

SIZES = {10_240: (640, 320, 1), 102_400: (1600, 800, 2)}
"""Triangles per part → (peg sections, hole sections, times each triangle is split in
four)."""

SCENE = """\
schema_version: 1
kind: scene
entries:
  - id: cell
    objects:
      - {{id: hole, role: part, shape: {{type: mesh, path: hole_{n}.stl}},
         pose: {{position_mm: [0, 0, -30]}}}}
      - {{id: peg, role: part, shape: {{type: mesh, path: peg_{n}.stl}},
         pose: {{position_mm: [0, 0, 5]}}}}
"""


def _write(folder: Path, n: int, peg_sections: int, hole_sections: int, splits: int) -> Path:
    peg = trimesh.creation.cylinder(radius=5, height=40, sections=peg_sections)
    hole = trimesh.creation.annulus(r_min=5.05, r_max=40, height=60, sections=hole_sections)
    for _ in range(splits):  # subdivide() splits each triangle in four
        peg, hole = peg.subdivide(), hole.subdivide()
    peg.export(folder / f"peg_{n}.stl")
    hole.export(folder / f"hole_{n}.stl")
    scene = folder / f"cell_{n}.yaml"
    scene.write_text(SCENE.format(n=n))
    return scene


def _read(folder: Path, n: int) -> float:
    """Seconds to read both parts' STL files with trimesh."""
    start = time.perf_counter()
    for part in ("peg", "hole"):
        trimesh.load(folder / f"{part}_{n}.stl")
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp())
    print(f"{'triangles per part':>18} {'read (s)':>9} {'derive (s)':>10} {'ratio':>6}  contacts")
    for n, (peg_sections, hole_sections, splits) in SIZES.items():
        scene = _write(folder, n, peg_sections, hole_sections, splits)
        faces = len(trimesh.load(folder / f"peg_{n}.stl").faces)
        reads, derives = [], []
        found = None
        for _ in range(args.repeats):
            reads.append(_read(folder, n))
            start = time.perf_counter()
            found = apo_kb.derive_contacts(scene, "peg")
            derives.append(time.perf_counter() - start)
        read, derive = statistics.median(reads), statistics.median(derives)
        assert found is not None
        labels = ", ".join(c.label or "?" for c in found.configuration.contacts)
        print(f"{faces:>18,} {read:>9.3f} {derive:>10.3f} {derive / read:>6.1f}  {labels}")


if __name__ == "__main__":
    main()
