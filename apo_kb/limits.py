"""The one place where input limits live: sizes, counts and physically plausible ranges.

A limit keeps a careless or hostile input from taking unbounded time or memory, or
from reaching arithmetic that overflows.  Each one is far above anything a real
assembly cell needs, and each exceeded limit is a diagnostic with a stable code
(``limit/*`` for sizes and counts, ``schema/range`` for values), never a crash.
``docs/reliability.md`` lists them with their reasons.

Example:
    >>> from apo_kb.limits import LIMITS
    >>> LIMITS.length_mm
    (1e-06, 1000000.0)
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LIMITS", "Limits"]


@dataclass(frozen=True)
class Limits:
    """Input limits, documented once."""

    file_bytes: int = 16 * 2**20
    """Largest YAML file read (16 MiB): a catalogue of 10,000 entries is about 5 MiB."""

    mesh_bytes: int = 256 * 2**20
    """Largest mesh file read (256 MiB: about five million triangles in binary STL)."""

    yaml_depth: int = 64
    """Deepest nesting of mappings and lists in a YAML file; catalogue files need 8."""

    yaml_values: int = 2_000_000
    """Most values (scalars, lists, mappings) one YAML file may build, aliases expanded."""

    alias_values: int = 100_000
    """Most values that aliases may add to one YAML file by expansion (a YAML "billion
    laughs" file of 1 KiB would otherwise expand to 10**9 values)."""

    number_digits: int = 400
    """Longest plain number, in characters: a float64 has at most 17 significant digits,
    and Python refuses to convert integers of over 4,300 digits."""

    point_contacts: int = 256
    """Most point contacts a configuration expands to.  The cone analysis is cubic in
    the count: 256 points take 0.5 s and 150 MB, 1,024 took 28 s and 9 GB (measured)."""

    template_parameters: int = 16
    """Most parameters of one sensing task model (the bundled ones have at most 4)."""

    feasible_samples: int = 1024
    """Most parameter points at which a template's expressions are checked by ``validate``."""

    length_mm: tuple[float, float] = (1e-6, 1e6)
    """Range of every length and position in millimetres (a nanometre to a kilometre):
    squares and products of such values stay far from float64 overflow and underflow."""

    sigma_mm: float = 1e3
    """Largest standard deviation of a position, in millimetres."""

    sigma_deg: float = 90.0
    """Largest standard deviation of an angle, in degrees."""

    theta_span_deg: float = 360.0
    """Widest azimuth range of a feasible set: wider repeats the same poses."""

    candidates: int = 20_000
    """Most candidate poses one plan may check (the bundled plans check at most 219)."""

    trials: int = 100_000
    """Most Monte Carlo trials per candidate (``simulate --trials``): at about 100 trials
    per second, a day's work for one candidate."""

    max_observations: int = 20
    """Most observations the simulated observe-adjust loop may make."""

    simulated_candidates: int = 100
    """Most candidate poses ``simulate --candidates`` may simulate per operation."""

    seed: int = 2**32 - 1
    """Largest random seed (seeds are 0 or more)."""

    jobs: int = 256
    """Most worker processes ``simulate --jobs`` may start."""


LIMITS = Limits()
"""The limits in force.  Nothing else in apo_kb spells one."""
