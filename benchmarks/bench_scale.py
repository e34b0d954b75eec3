"""Do the templates scale?  Each bundled operation with its whole cell scaled by 1, 2 and 4
(``bench_calibration.build``), clearance, errors and sensor noise unchanged: the
template's predicted success at its chosen pose.  A template that scales with its part
plans a larger part about as well (issue 10, item 5).

    python benchmarks/bench_scale.py              # --factors 1,2,4
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_calibration as bench

from apo_kb.planning.strategy import plan


def table(
    factors: list[float], archetypes: list[str] | None = None
) -> dict[str, list[float | None]]:
    """Instance → the chosen pose's P at each factor (None: no feasible pose)."""
    kb0 = bench.base()
    rows: dict[str, list[float | None]] = {}
    for archetype in archetypes or list(bench.ARCHETYPES):
        dimension = bench.ARCHETYPES[archetype][0]
        instance = kb0.instances[archetype].value
        u = instance.uncertainty
        rows[archetype] = []
        for k in factors:
            spec = bench.Spec(
                0,
                archetype,
                instance.dimensions[dimension] * k,
                instance.clearance_mm,
                u.object_position_sigma_mm,
                u.robot_position_sigma_mm,
                1.0,
                0.0,
                False,
            )
            kb, operation = bench.build(spec)
            chosen = plan(kb, operation).chosen
            rows[archetype].append(None if chosen is None else chosen.probability)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--factors", default="1,2,4")
    args = parser.parse_args()
    factors = [float(f) for f in args.factors.split(",")]
    print(f"{'operation':<26}" + "".join(f"{'x' + format(k, 'g'):>10}" for k in factors))
    for archetype, values in table(factors).items():
        shown = "".join(f"{'none' if v is None else format(v, '.3f'):>10}" for v in values)
        print(f"{archetype:<26}{shown}")


if __name__ == "__main__":
    main()
