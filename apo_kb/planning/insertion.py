"""The insertion's probability: that a Gaussian relative error lies within the clearance.

With clearance ``c`` per side, ``P = ∏_j P(|μ_j + e_j| ≤ c)`` over the observed
translations (``erf(c / (√2 σ_j))`` when ``μ_j = 0``), times the rotation's
``P(|μ_θ + e_θ| ≤ c / lever)`` when the rotation is observed: the independent form of
:mod:`~apo_kb.planning.evaluation`'s default evaluator, which
:mod:`~apo_kb.planning.shadows` and the trials' loop (:mod:`~apo_kb.sensing.trials`)
take too.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.special import erf

from apo_kb.tolerance import TOL

__all__ = ["inside_probabilities", "success_probabilities", "success_probability"]

FloatArray = NDArray[np.float64]


def success_probabilities(
    covariance: FloatArray,
    translations: int,
    clearance_mm: float,
    lever_mm: float | None,
    mean: FloatArray,
) -> FloatArray:
    """:func:`success_probability` for a stack of covariances and means (leading axis)."""
    variances = np.diagonal(covariance, axis1=-2, axis2=-1)
    return inside_probabilities(variances, translations, clearance_mm, lever_mm, mean)


def inside_probabilities(
    variances: FloatArray,
    translations: int,
    clearance_mm: float,
    lever_mm: float | None,
    mean: FloatArray,
) -> FloatArray:
    """:func:`success_probabilities` from the errors' variances alone (any leading axes)."""
    variances = np.maximum(variances, 0.0)
    half = np.full(variances.shape[-1], clearance_mm)
    half[translations:] = clearance_mm / (lever_mm or 1.0)
    sigma = np.sqrt(variances)
    scale = np.sqrt(2) * np.maximum(sigma, TOL.round_off)
    inside = 0.5 * (erf((half - mean) / scale) + erf((half + mean) / scale))
    exact = (np.abs(mean) <= half).astype(np.float64)
    return np.asarray(np.where(sigma > 0, inside, exact).prod(axis=-1), dtype=np.float64)


def success_probability(
    covariance: FloatArray,
    translations: int,
    clearance_mm: float,
    lever_mm: float | None,
    mean: FloatArray | None = None,
) -> float:
    """``∏ P(|e_j| ≤ c)`` over the first ``translations`` DOFs of a Gaussian relative
    error of ``covariance`` about ``mean`` (zero when not given; ``erf(c / (√2 σ_j))``
    then), times the rotation's factor when the covariance has a rotation row after
    them."""
    mu = np.zeros(len(covariance)) if mean is None else mean
    return float(success_probabilities(covariance, translations, clearance_mm, lever_mm, mu))
