"""Names of the admissible regions on the Gaussian sphere.

The feasible translations form a cone ``C = L ⊕ C'`` where ``L`` is the
maintaining subspace and ``C'`` a pointed cone that spans the detaching
subspace ``D``.  Its trace on the unit sphere is therefore fixed, up to shape,
by ``(dim L, dim D)``, and each of the ten triplets has one region name.

Example:
    >>> region_name((2, 1, 0))
    'hemisphere'
"""

from __future__ import annotations

from typing import Final

__all__ = ["REGIONS", "TRIPLETS", "region_name"]

Triplet = tuple[int, int, int]

REGIONS: Final[dict[Triplet, str]] = {
    (3, 0, 0): "whole sphere",
    (2, 1, 0): "hemisphere",
    (2, 0, 1): "great circle",
    (1, 2, 0): "lune",
    (1, 1, 1): "half circle",
    (1, 0, 2): "two antipodal points",
    (0, 3, 0): "spherical polygon",
    (0, 2, 1): "arc",
    (0, 1, 2): "one point",
    (0, 0, 3): "nothing",
}
"""Region of the admissible translations on the Gaussian sphere, by triplet."""

TRIPLETS: Final[tuple[Triplet, ...]] = tuple(REGIONS)
"""The ten translational triplets (maintaining, detaching, constraining)."""


def region_name(triplet: Triplet) -> str:
    """Return the Gaussian-sphere region of a translational triplet.

    Raises:
        KeyError: when ``triplet`` is not one of the ten (its entries must be
            non-negative and sum to 3).
    """
    return REGIONS[triplet]
