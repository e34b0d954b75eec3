"""The one place where numerical tolerances live.

apo_kb decides every contact question (is this direction feasible, is this
normal an implicit equality, do these vectors span a plane) by the sign of a
polynomial in the input coordinates.  Two arithmetics are used:

* **Exact.**  When every vector of a question is, up to a positive factor, an
  integer vector whose entries are small enough (see :data:`TOL`), the
  polynomials are evaluated on those integers in float64, where every
  intermediate value is an integer below 2**53 and therefore exact.  The
  comparison threshold is then zero: no tolerance is involved at all.
  Decimal inputs such as ``0.6`` count as exact (``0.6`` is read as 3/5),
  so a user's typed ``[0.6, 0.8, 0]`` is treated as the direction (3, 4, 0).
* **Float.**  Otherwise vectors are normalised to unit length and a value is
  taken as zero when its magnitude is at most :attr:`Tolerance.zero`, which is
  relative because all vectors involved are unit vectors.

Example:
    >>> from apo_kb.tolerance import TOL
    >>> TOL.zero
    1e-09
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TOL", "Tolerance"]


@dataclass(frozen=True)
class Tolerance:
    """Numerical thresholds used by the geometry code, documented once."""

    zero: float = 1e-9
    """Float arithmetic: a dot, cross or triple product of unit vectors whose
    magnitude is at most this is zero.  1e-9 rad is far below any machining
    tolerance and far above float64 round-off for the products involved."""

    decimal_scale: int = 10**6
    """A coordinate counts as an exact decimal when it is an integer multiple
    of ``1 / decimal_scale`` (six digits after the point)."""

    exact_max_translation: int = 4096
    """Largest integer entry allowed on the exact path of the translational
    analysis.  Its highest-degree test is a degree-4 polynomial of at most 12
    terms, so 12 * 4096**4 < 2**53 keeps every value exact in float64."""

    exact_max_rotation: int = 2**16
    """Largest integer entry allowed on the exact path of the rotational test,
    a triple product (6 terms of degree 3): 6 * 2**48 < 2**53."""

    planarity: float = 1e-6
    """A face contact polygon is planar and perpendicular to its normal when no
    vertex is farther than this, relative to the polygon's size, from the plane
    through its first vertex.  A modelling tolerance for typed coordinates."""

    round_off: float = 1e-12
    """Relative size of float64 round-off in the linear algebra here: basis entries below it
    are zero, and two candidate axes within it of each other are a tie."""

    lp_feasibility: float = 1e-7
    """The LP reference formulation: an optimum at most this is zero (HiGHS's default
    feasibility tolerance)."""

    visibility: float = 1e-3
    """A ray from the sensor that first hits the scene within this fraction of its length
    before a feature point hits the point's own surface: the point is visible."""

    visibility_mm: float = 0.5
    """At most this much, in millimetres: the slack :attr:`visibility` gives a ray of a
    long sight line (a depth camera's, a metre or more away), where a thousandth of its
    length would hide a shadow a few pixels wide (:func:`sight_slack`)."""

    fit_mm: float = 1e-3
    """Absolute part of the tolerance within which a declared clearance equals the one the
    dimensions give, and a scene shape's size equals the dimension it measures: 1 µm,
    below any clearance worth planning a sensor for."""

    chord_mm: float = 1e-3
    """A round scene shape (``cylinder``, ``annulus``) is meshed with enough sides that no
    side's chord lies farther than this inside its circle (1 µm, as :attr:`fit_mm`).  With a
    fixed 48 sides a 24 mm peg's chords lay up to 0.051 mm inside it, and a fit of its face
    from points near its silhouette magnified that into a 0.12 mm error of its centre
    (docs/calibration.md, cause 22)."""

    fit_relative: float = 0.01
    """Relative part of the same tolerance (1 % of the value): typed values are rounded."""

    edge_probe: float = 0.05
    """An edge sample is checked for a surface beside it at this fraction of the feature's
    size (at most ``edge_probe_mm``) on either side across the edge: a real edge has its
    face on one side; an edge where the part is not has nothing on either."""

    edge_probe_mm: float = 0.5
    """The largest step of that probe, in millimetres: below half a narrow slot's width, so
    one probe of a slot's edge still lands on the face beside the slot."""

    pass_through_mm: float = 1e-4
    """How far past a surface a ray that passes through an object starts again
    (:meth:`~apo_kb.sensor_geometry.scene.SceneGeometry.first_hits_past`): beyond the
    round-off of where it met the surface, far below any feature's size."""

    pass_through_max_mm: float = 1e-2
    """The farthest past a surface such a ray starts again where the caster keeps meeting
    that surface behind the start (each time ten times farther, from
    :attr:`pass_through_mm`): a ray that runs along a face can meet it again and again,
    and a start a millimetre on would step over the other objects' surfaces there."""

    search_margin_mm: float = 1.0
    """What a scan's search window adds to the three deviations of the displacement
    within which a feature's points are looked for (``sensor_geometry/features.search_window``)."""

    angle_deg: float = 1e-9
    """An angle within this many degrees of a sensor's limit (field of view, incidence) is
    at the limit, which is allowed.  A pose aimed exactly at the limit (a 30° elevation
    onto a wall with a 60° limit) would otherwise pass or fail by the last bit of
    ``arccos``, which differs between CPUs (numpy picks its SIMD kernels per machine)."""

    length: float = 1e-9
    """Relative length below which two points coincide or a length is zero
    (relative to the size of the geometry involved)."""

    contact_gap_mm: float = 0.2
    """Contacts derived from a scene's geometry (:mod:`apo_kb.derivation`): two surfaces
    facing each other no farther apart than this touch, by default.  Above the clearance
    of a sliding fit (0.01–0.1 mm per side), below the gaps that are not contacts; a user
    sets it per run (``--tolerance-mm``)."""

    facing_deg: float = 0.5
    """Two faces face each other when their outward normals are opposite within this
    angle, and a cylinder's axis is parallel to another's, or to a face, within it."""

    coplanar_deg: float = 1e-3
    """Neighbouring triangles of a mesh whose normals differ by at most this angle lie in
    one plane (the facets of a face)."""

    smooth_deg: float = 30.0
    """Neighbouring triangles whose normals differ by more than :attr:`coplanar_deg` and at
    most this may be facets of one curved surface (a cylinder tessellated with at least 12
    sides); beyond it the edge is a crease (a box's 90°)."""

    cylinder_fit: float = 1e-3
    """A curved patch is a cylinder when its normals are perpendicular to one axis within
    this (as a sine) and its vertices lie on one circle about it within this fraction of
    the radius (float32 STL coordinates are good to about 1e-7)."""

    sure_count: float = 1e-4
    """A small face whose least count at any phase leaves its fit enough points through the
    median-level rule with a probability within this of 1 is given that probability without
    following its count phase by phase (:func:`~apo_kb.primitives.planar_face.patch_counts`,
    a lower bound)."""


TOL = Tolerance()
"""The tolerances in force.  Nothing else in apo_kb spells a threshold."""
