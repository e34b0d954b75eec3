"""Benchmark: how the cost of contact analysis grows with configurations and contacts.

Run:  python benchmarks/bench_contact_scaling.py [--svg docs/figures/contact-scaling.svg]

Two curves, each measured for the batched engine (``analyse_batch``) and, in the same
run, for the baseline of one configuration at a time (``ContactSet.from_arrays`` +
``analyse``):

* time per configuration against the number of configurations analysed together (the
  benchmark's mix of ``bench_contact.py``: 0 to 8 contacts, half small-integer normals,
  half float);
* time per configuration against the contacts per configuration (batches of 2,000
  configurations of exactly k contacts, small-integer normals: many repeat, as a face's
  corners do).

Each point is the median of three passes.  BLAS threads are limited to one; everything
runs in this process on one core.
"""

from __future__ import annotations

import argparse
import os
import sys

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from apo_kb.contact import ContactSet, analyse, analyse_batch  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from bench_contact import batch  # noqa: E402
from common import loglog_svg, median_seconds  # noqa: E402

Configs = list[tuple[np.ndarray, np.ndarray]]


def per_configuration(configs: Configs) -> tuple[float, float]:
    """Median seconds per configuration: batched, one by one."""

    def batched() -> None:
        analyse_batch([p for p, _ in configs], [n for _, n in configs])

    def one_by_one() -> None:
        for p, n in configs:
            analyse(ContactSet.from_arrays(p, n))

    return tuple(median_seconds(f) / len(configs) for f in (batched, one_by_one))  # type: ignore[return-value]


def with_contacts(count: int, k: int, seed: int) -> Configs:
    rng = np.random.default_rng(seed)
    configs = []
    for _ in range(count):
        normals = rng.integers(-2, 3, size=(k, 3)).astype(float)
        normals[np.abs(normals).sum(axis=1) == 0] = [0.0, 0.0, 1.0]
        configs.append((rng.integers(-5, 6, size=(k, 3)).astype(float), normals))
    return configs


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--svg", help="write both curves to this SVG file (and -contacts.svg)")
    args = parser.parse_args()
    by_count: dict[str, list[tuple[float, float]]] = {"batched": [], "one by one": []}
    print("configurations  batched µs/config  one by one µs/config  ratio")
    for count in (1, 10, 100, 1000, 10000):
        fast, slow = per_configuration(batch(count, 0))
        by_count["batched"].append((count, fast * 1e6))
        by_count["one by one"].append((count, slow * 1e6))
        print(f"{count:14d}  {fast * 1e6:17.1f}  {slow * 1e6:20.1f}  {slow / fast:5.1f}x")
    by_contacts: dict[str, list[tuple[float, float]]] = {"batched": [], "one by one": []}
    print("contacts  batched µs/config  one by one µs/config  ratio  (2,000 configurations)")
    for k in (1, 2, 4, 8, 16, 32, 64):
        fast, slow = per_configuration(with_contacts(2000, k, k))
        by_contacts["batched"].append((k, fast * 1e6))
        by_contacts["one by one"].append((k, slow * 1e6))
        print(f"{k:8d}  {fast * 1e6:17.1f}  {slow * 1e6:20.1f}  {slow / fast:5.1f}x")
    if args.svg:
        root, ext = os.path.splitext(args.svg)
        with open(args.svg, "w", encoding="utf-8") as stream:
            stream.write(
                loglog_svg(
                    "contact analysis: cost per configuration",
                    "configurations",
                    "µs per configuration",
                    by_count,
                )
            )
        with open(f"{root}-contacts{ext}", "w", encoding="utf-8") as stream:
            stream.write(
                loglog_svg(
                    "contact analysis: cost per configuration",
                    "contacts per configuration",
                    "µs per configuration",
                    by_contacts,
                )
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
