"""The vision rule: which DOFs of a transition go from maintaining to constraining.

An assembly operation is a transition from an initial contact state to a final
one (DESIGN.md section 3).  For translation the DOFs to observe are the
subspace ``L_initial ∩ K_final``; for the rotation, maintaining before and
constraining after.  A transition needs vision when either is non-empty.

The dimension of ``L_initial ∩ K_final`` is ``dim K_final − rank(N_i G^T)``,
where ``N_i`` are the initial normals and the rows of ``G`` (the final implicit
normals) span ``K_final``; on the exact path this rank is computed on integers.

Example:
    >>> from apo_kb.contact import ContactSet, analyse
    >>> free = analyse(ContactSet.from_arrays([], []))
    >>> slot = analyse(ContactSet.from_arrays([[1, 0, 0], [-1, 0, 0]],
    ...                                       [[-1, 0, 0], [1, 0, 0]]))
    >>> need = classify(free, slot)
    >>> need.needs_vision, need.observe_translation.tolist()
    (True, [[1.0, 0.0, 0.0]])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactAnalysis
from apo_kb.contact.subspace import exact_rank, float_rank, span_basis

__all__ = ["DofChange", "VisionNeed", "classify", "observe_dimension"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DofChange:
    """How many translational DOFs change type, by kind of change."""

    maintaining_to_detaching: int
    """Compliant motion finds the new contact: no vision."""

    detaching_to_constraining: int
    """The held contact keeps the position: no vision."""

    maintaining_to_constraining: int
    """No contact before mating: these DOFs must be observed."""


@dataclass(frozen=True, eq=False)
class VisionNeed:
    """The vision rule applied to one transition."""

    initial: ContactAnalysis
    """The initial contact state."""

    final: ContactAnalysis
    """The final contact state."""

    observe_translation: FloatArray
    """Orthonormal basis (rows) of ``L_initial ∩ K_final``; empty when none."""

    observe_rotation: bool
    """Whether the rotation goes from maintaining to constraining."""

    with_rotation: bool = True
    """Whether the rotation is part of the analysis (False: translation only)."""

    @property
    def needs_vision(self) -> bool:
        """Whether any DOF must be observed before mating."""
        return len(self.observe_translation) > 0 or self.observe_rotation

    @property
    def translation_change(self) -> DofChange:
        """Counts of translational DOFs by kind of type change."""
        (mi, _, ci), (mf, _, cf) = self.initial.translation.triplet, self.final.translation.triplet
        m_to_c = len(self.observe_translation)
        d_to_c = cf - ci - m_to_c
        return DofChange(mi - mf - m_to_c, d_to_c, m_to_c)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (part of the ``apo-kb classify`` record)."""
        return {
            "initial": {
                "sextuplet": list(self.initial.sextuplet),
                "triplet": list(self.initial.translation.triplet),
            },
            "final": {
                "sextuplet": list(self.final.sextuplet),
                "triplet": list(self.final.translation.triplet),
            },
            "observe": {
                "translation": [[float(x) + 0.0 for x in row] for row in self.observe_translation],
                "rotation": self.observe_rotation,
            },
            "needs_vision": self.needs_vision,
        }


def observe_dimension(initial: ContactAnalysis, final: ContactAnalysis) -> int:
    """``dim(L_initial ∩ K_final)``, exactly when both analyses are exact."""
    ti, tf = initial.translation, final.translation
    dim_k = tf.triplet[2]
    if dim_k == 0 or ti.triplet[0] == 0:
        return 0
    if len(ti.working_normals) == 0:
        return dim_k
    if ti.exact and tf.exact:
        product = ti.working_normals @ tf.working_normals[tf.implicit].T
        return dim_k - exact_rank(product)
    product = ti.unit_normals @ tf.constraining.T
    return dim_k - float_rank(product)


def classify(
    initial: ContactAnalysis, final: ContactAnalysis, *, with_rotation: bool = True
) -> VisionNeed:
    """Apply the vision rule to the transition ``initial → final``.

    With ``with_rotation=False`` (the translation-only analysis) the rotation is
    never observed.
    """
    basis = observe_basis(initial, final)
    return VisionNeed(
        initial, final, basis, rotation_observed(initial, final, with_rotation), with_rotation
    )


def observe_basis(initial: ContactAnalysis, final: ContactAnalysis) -> FloatArray:
    """Canonical orthonormal basis (rows) of ``L_initial ∩ K_final``; empty when none."""
    dim = observe_dimension(initial, final)
    if dim == 0:
        return np.zeros((0, 3))
    k_final = final.translation.constraining
    normals = initial.translation.unit_normals
    if len(normals) == 0:
        return k_final
    _, _, vt = np.linalg.svd(normals @ k_final.T)
    null = vt[len(vt) - dim :]
    return span_basis(null @ k_final, dim)


def rotation_observed(
    initial: ContactAnalysis, final: ContactAnalysis, with_rotation: bool
) -> bool:
    """Whether the rotation goes from maintaining to constraining (and is analysed at all)."""
    return (
        with_rotation
        and initial.rotation.kind == "maintaining"
        and final.rotation.kind == "constraining"
    )
