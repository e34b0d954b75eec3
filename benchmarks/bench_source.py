"""What the input limits cost: YAML loading with and without the nesting pre-pass.

The nesting of a file is measured on libyaml's parser events before it is composed
(``apo_kb.source._too_deep``), because the C composer recurses and a file nested deeply
enough overflows its stack.  This benchmark loads the bundled catalogue's files with the
pass and without it, alternating, in the same run, and reports the ratio; it also times
the refusal of a YAML alias bomb and of 100,000 levels of nesting.

    python benchmarks/bench_source.py            # --repeats N
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from apo_kb import source
from apo_kb.kb import default_catalog


def _load_all(texts: list[str]) -> float:
    start = time.perf_counter()
    for text in texts:
        source.load_text(text, "bench.yaml")
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    files = sorted(Path(default_catalog()).rglob("*.yaml"))
    texts = [f.read_text(encoding="utf-8") for f in files]
    checked = sum(1 for t in texts if t.count("[") + t.count("{") > source.LIMITS.yaml_depth)
    real = source._too_deep
    with_pass, without = [], []
    for _ in range(args.repeats):  # alternate, so drifts of the machine hit both alike
        with_pass.append(_load_all(texts))
        source._too_deep = lambda text: None  # type: ignore[assignment]
        without.append(_load_all(texts))
        source._too_deep = real
    a, b = statistics.median(with_pass), statistics.median(without)
    print(f"bundled catalogue: {len(texts)} files, {checked} take the nesting pass")
    print(f"load with the pass    {a * 1e3:8.2f} ms (median of {args.repeats})")
    print(f"load without the pass {b * 1e3:8.2f} ms")
    print(f"ratio                 {a / b:8.2f}")
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(97 + i)}: &{chr(97 + i)} [{', '.join([f'*{chr(96 + i)}'] * 10)}]\n"
        for i in range(1, 10)
    )
    deep = "a: " + "[" * 100_000 + "]" * 100_000 + "\n"
    for name, text in (("alias bomb (10**10 values)", bomb), ("100,000 levels", deep)):
        start = time.perf_counter()
        document = source.load_text(text, "x.yaml")
        elapsed = time.perf_counter() - start
        print(f"{name:<28} refused in {elapsed * 1e3:7.1f} ms: {document.diagnostics[0].code}")


if __name__ == "__main__":
    main()
