"""Simulated trials per second in two checkouts of apo_kb, measured alternately.

The bundled peg's chosen pose, 60 trials after a warm-up of 5 (its plan included, as
``simulate`` makes it), in the checkout given; run two checkouts alternately, because the
machines here are noisy:

    git worktree add /tmp/base 25696b9
    for i in 1 2; do
      python benchmarks/bench_trial_versions.py /tmp/base
      python benchmarks/bench_trial_versions.py .
    done
"""

from __future__ import annotations

import sys
import time
from pathlib import Path


def main() -> None:
    root = Path(sys.argv[1]).resolve()
    sys.path.insert(0, str(root))  # the checkout's own apo_kb, not the installed one
    from apo_kb import kb as catalogue
    from apo_kb.sensing import simulate as simulation

    # read_catalog since the public API took the name load_catalog
    read = getattr(catalogue, "read_catalog", None) or catalogue.load_catalog
    kb = read(root / "catalog")
    simulation.simulate(kb, "peg_in_hole_r5", trials=5, seed=0, candidates=1)
    start = time.perf_counter()
    simulation.simulate(kb, "peg_in_hole_r5", trials=60, seed=0, candidates=1)
    print(f"{root}: {60 / (time.perf_counter() - start):.1f} trials/s")


if __name__ == "__main__":
    main()
