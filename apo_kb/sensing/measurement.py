"""What measuring a feature from one scan needs besides its fit: how far a point may be off
to leave another surface's points out (a point's deviation is
:func:`~apo_kb.primitives.fits.point_sigma`, which the fits also take as the least
variance they claim).  Each kind of feature fits itself
(:meth:`apo_kb.primitives.base.Primitive.measure`)."""

from __future__ import annotations

__all__ = ["OUTLIER_SIGMAS"]

OUTLIER_SIGMAS = 3.0
"""A face's point this many noise deviations off the median level is not the face's."""
