"""The simulated range finder and the fits, against known geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from apo_kb.kb import read_catalog
from apo_kb.primitives import kind_of
from apo_kb.primitives.fits import FittingError, fit_circle, fit_line, fit_plane
from apo_kb.sensing.events import face_events
from apo_kb.sensing.lrf import ScanLine, SimulatedLRF
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import pose
from apo_kb.sensor_geometry.scene import RAY_BATCH, pose_matrix
from apo_kb.tolerance import TOL
from tests.conftest import CATALOG

SENSOR = read_catalog(CATALOG).sensors["lrf"].value
DEEP = SENSOR.model_copy(
    update={"range": SENSOR.range.model_copy(update={"working_area_mm": [60.0, 400.0]})}
)


def _box(size: list[float], centre: list[float]) -> trimesh.Trimesh:
    return trimesh.creation.box(extents=size, transform=pose_matrix(centre, [0, 0, 0]))


def _edges_of(f: PlannedFeature, lines: list[ScanLine]) -> np.ndarray:
    """Per laser line, the event nearest to ``f`` within 1.5 mm where the line leaves the
    edge's face (vertical normal, three range deviations), as the simulator's association
    picks one per line."""
    normal = f.normal if f.normal is not None else np.array([0.0, 0.0, 1.0])
    events = face_events(lines, f.centre, normal, 3 * SENSOR.noise.sigma_range_mm)
    distance = kind_of(f).edge_distance(f, events.points)
    chosen = []
    for k in range(len(lines)):
        mine = np.flatnonzero((events.line == k) & (distance <= 1.5))
        if len(mine):
            chosen.append(events.points[mine[np.argmin(distance[mine])]])
    return np.array(chosen).reshape(-1, 3)


def test_a_straight_edge_is_recovered_within_its_fitted_uncertainty() -> None:
    """A 40 mm block on a table, displaced by (0.3, -0.8) mm and 2 degrees; its top edge at
    y = -20 is found from eleven laser lines crossing it (the nominal edge is outside both
    bounds below)."""
    meshes = {"table": _box([300, 300, 10], [0, 0, -25]), "block": _box([40, 40, 20], [0, 0, -10])}
    truth = pose_matrix([0.3, -0.8, 0.0], [0.0, 0.0, 2.0])
    # the table lies beyond the sensor's depth of field here: lift that limit, so that the
    # laser lines give points on both sides of the edge
    lrf = SimulatedLRF(DEEP, meshes)
    p = pose(np.array([0.0, -20.0, 0.0]), 0.0, 45.0, 250.0, DEEP, 12.0)
    lines = lrf.scan(p, np.random.default_rng(1), {"block": truth})
    edge = PlannedFeature(
        "e1",
        "block",
        "straight_edge",
        "edge",
        directions=np.array([[0.0, 1.0, 0.0]]),
        fixes_rotation=True,
        centre=np.array([0.0, -20.0, 0.0]),
        size=40.0,
        direction=np.array([1.0, 0.0, 0.0]),
    )
    edges = _edges_of(edge, lines)
    fit = fit_line(edges)
    assert fit.count == len(lines)  # one edge point per line
    true_direction = truth[:3, 0][:2]
    true_point = (truth @ np.array([0.0, -20.0, 0.0, 1.0]))[:2]
    angle = math.acos(min(1.0, abs(float(fit.direction @ true_direction))))
    offset_error = abs(float(fit.normal @ (true_point - fit.point)))
    # an edge point lies up to half a ray spacing from the edge along its laser line; with
    # the pose and the truth fixed that error is systematic (the same in every scan), so
    # the fit's residuals do not show it: the bounds add it to the noise's four sigmas
    half = p.ray_spacing_mm / 2
    span = float(np.ptp(edges[:, :2] @ fit.direction))
    assert offset_error < 4 * fit.sigma_offset + half
    assert angle < 4 * fit.sigma_angle + 2 * half / span
    assert fit.sigma_offset < 0.1  # far below the 0.3 mm displacement it must see


def test_a_hole_rim_circle_is_recovered_within_its_fitted_uncertainty() -> None:
    """A 5 mm hole in a plate, displaced by (0.25, 0.4) mm: its rim from one oblique scan."""
    plate = trimesh.creation.annulus(
        r_min=5.0,
        r_max=40.0,
        height=20.0,
        sections=256,
        transform=pose_matrix([0, 0, -10], [0, 0, 0]),
    )
    meshes = {"plate": plate, "floor": _box([300, 300, 10], [0, 0, -25])}
    truth = pose_matrix([0.25, 0.4, 0.0], [0, 0, 0])
    lrf = SimulatedLRF(SENSOR, meshes)
    p = pose(np.zeros(3), 0.0, 45.0, 250.0, SENSOR, 20.0)
    lines = lrf.scan(p, np.random.default_rng(2), {"plate": truth})
    hole = PlannedFeature(
        "e1",
        "plate",
        "circular_edge",
        "rim",
        directions=np.eye(3)[:2],
        fixes_rotation=False,
        centre=np.zeros(3),
        size=5.0,
    )
    rim = _edges_of(hole, lines)
    fit = fit_circle(rim)
    sigma = np.sqrt(np.diag(fit.covariance))
    assert np.all(np.abs(fit.centre - truth[:2, 3]) < 4 * sigma[:2])
    assert abs(fit.radius - 5.0) < 4 * sigma[2] + 0.02  # the mesh's 256-gon is 0.0004 mm short
    assert (rim[:, 1] < 0).any() and (rim[:, 1] > 0).any()  # where each line enters and leaves


def test_a_plane_offset_is_recovered() -> None:
    meshes = {"block": _box([40, 40, 20], [0, 0, -10])}
    truth = pose_matrix([0.0, 0.0, 0.15], [0, 0, 0])
    lines = SimulatedLRF(SENSOR, meshes).scan(
        pose(np.zeros(3), 0.0, 45.0, 250.0, SENSOR, 10.0),
        np.random.default_rng(3),
        {"block": truth},
    )
    points = np.concatenate([line.points[line.valid] for line in lines])
    fit = fit_plane(points)
    assert fit.count > 100
    assert abs(fit.offset - 0.15) < 4 * fit.sigma_offset
    assert fit.normal[2] == pytest.approx(1.0, abs=TOL.visibility)  # a 0.06° tilt at most


def test_the_scan_is_repeatable_and_noisy() -> None:
    meshes = {"block": _box([40, 40, 20], [0, 0, -10])}
    lrf = SimulatedLRF(SENSOR, meshes)
    p = pose(np.zeros(3), 0.0, 45.0, 250.0, SENSOR, 10.0)
    a = lrf.scan(p, np.random.default_rng(7))
    b = lrf.scan(p, np.random.default_rng(7))
    c = lrf.scan(p, np.random.default_rng(8))
    assert all(
        np.array_equal(x.points, y.points, equal_nan=True) for x, y in zip(a, b, strict=True)
    )
    assert not all(
        np.array_equal(x.points, y.points, equal_nan=True) for x, y in zip(a, c, strict=True)
    )
    z = np.concatenate([line.points[line.valid][:, 2] for line in a])
    assert (
        0.5 * SENSOR.noise.sigma_range_mm
        < np.std(z) / math.sin(math.radians(45))
        < 2 * SENSOR.noise.sigma_range_mm
    )


def test_too_few_points_are_a_fitting_error() -> None:
    with pytest.raises(FittingError):
        fit_line(np.zeros((2, 3)))
    with pytest.raises(FittingError):
        fit_circle(np.array([[0.0, 0], [1, 1], [2, 2], [3, 3]]))
    with pytest.raises(FittingError):
        fit_plane(np.array([[0.0, 0, 0], [1, 1, 1], [2, 2, 2]]))


@pytest.mark.parametrize("batch", [100, None])
def test_the_scan_does_not_depend_on_the_ray_batch_or_engine(
    batch: int | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Rays cast in batches of 100 (not a multiple of a line), all at once, or through
    trimesh's own engine give the same points."""
    meshes = {"table": _box([300, 300, 10], [0, 0, -25]), "block": _box([40, 40, 20], [0, 0, -10])}
    p = pose(np.array([0.0, -20.0, 0.0]), 0.0, 45.0, 250.0, SENSOR, 12.0)
    offsets = {"block": pose_matrix([0.3, -0.2, 0.0], [0.0, 0.0, 0.5])}
    monkeypatch.setitem(RAY_BATCH, "embree", batch)
    reference = SimulatedLRF(SENSOR, meshes, "trimesh").scan(p, np.random.default_rng(4), offsets)
    lines = SimulatedLRF(SENSOR, meshes, "embree").scan(p, np.random.default_rng(4), offsets)
    assert sum(int(line.valid.sum()) for line in lines) > 1000
    for got, expected in zip(lines, reference, strict=True):
        assert np.array_equal(got.valid, expected.valid)
        assert np.allclose(
            got.points[got.valid], expected.points[expected.valid], atol=TOL.planarity
        )


def test_a_short_arc_gives_the_centre_when_the_radius_is_known() -> None:
    """Six points on 60 degrees of a 5 mm circle: with the radius known the centre is
    recovered within its fitted uncertainty; the free fit needs the whole circle's worth."""
    rng = np.random.default_rng(2)
    angles = np.radians(np.linspace(20, 80, 6))
    centre = np.array([0.3, -0.2])
    points = centre + 5.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    points += rng.normal(0, 0.01, points.shape)
    fit = fit_circle(points, radius=5.0, guess=np.zeros(2))
    sigma = np.sqrt(np.diag(fit.covariance)[:2])
    assert np.all(np.abs(fit.centre - centre) < 4 * sigma)
    assert fit.radius == 5.0 and fit.covariance[2, 2] == 0.0
    with pytest.raises(FittingError, match="at least 3"):
        fit_circle(points[:2], radius=5.0)


def test_a_corner_the_laser_sees_both_sides_of_ends_its_face() -> None:
    """A block's top edge seen from its side: top and side face are both lit, so the edge is
    no step; where the lines leave the top face, one event per line lies on the edge,
    within half a ray spacing along its line."""
    meshes = {"block": _box([40, 40, 20], [0, 0, -10])}
    lrf = SimulatedLRF(SENSOR, meshes)
    # looking towards -x at 45 degrees, obliquely so that the laser lines cross the edge:
    # the laser meets the top (z = 0) and the side x = 20
    p = pose(np.array([20.0, 0.0, 0.0]), 150.0, 45.0, 250.0, SENSOR, 6.0)
    lines = lrf.scan(p)  # without noise
    events = face_events(lines, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.01)
    near = events.points[np.hypot(events.points[:, 0] - 20.0, events.points[:, 2]) < 0.5]
    assert len(near) == len(lines)  # one per laser line
    assert np.allclose(near[:, 2], 0.0, atol=1e-9)  # on the face's plane
    assert np.allclose(near[:, 0], 20.0, atol=p.ray_spacing_mm / 2)


def test_points_outside_the_working_area_are_not_kept() -> None:
    """The sensor keeps points within 60 mm along the slit and 20 mm in depth about the
    standoff: a floor 30 mm below the target gives none, a plate at the target only within
    the 60 mm."""
    meshes = {"plate": _box([200, 200, 4], [0, 0, -2]), "floor": _box([400, 400, 4], [0, 0, -32])}
    p = pose(np.zeros(3), 0.0, 60.0, 250.0, SENSOR, 4.0)
    lines = SimulatedLRF(SENSOR, meshes).scan(p)
    along, depth = SENSOR.range.working_area_mm or [0.0, 0.0]
    for line in lines:
        kept = line.valid
        assert kept.any() and np.all(np.abs(line.along[kept]) <= along / 2)
        assert np.all(np.abs(line.points[kept, 2]) < TOL.length)  # the plate only
        assert np.all(np.abs((line.points[kept] - line.origin) @ p.view - 250.0) <= depth / 2)
    whole = SENSOR.model_copy(
        update={"range": SENSOR.range.model_copy(update={"working_area_mm": [80.0, 400.0]})}
    )
    wide = SimulatedLRF(whole, meshes).scan(p)
    assert sum(int(w.valid.sum()) for w in wide) > sum(int(n.valid.sum()) for n in lines)


def test_a_face_met_more_steeply_than_the_limit_gives_no_point() -> None:
    """Cause 31 (docs/calibration.md): the sensor model's ``max_incidence_deg`` (60° for
    the bundled laser) is the steepest a laser ray may meet a surface and still give a
    point; the plan rejected steeper samples while the simulated laser returned them.  A
    plate tilted so that the rays meet it at about 50° gives points, at about 70° none; a
    laser whose limit is 80° sees both."""
    p = pose(np.zeros(3), 0.0, 90.0 - 1e-9, 250.0, DEEP, 4.0)  # looking straight down
    steep = DEEP.model_copy(
        update={"range": DEEP.range.model_copy(update={"max_incidence_deg": 80.0})}
    )
    for tilt, seen in ((50.0, True), (70.0, False)):
        corners = [[-30.0, -30, 0], [30, -30, 0], [30, 30, 0], [-30, 30, 0]]
        plate = trimesh.Trimesh(vertices=corners, faces=[[0, 1, 2], [0, 2, 3]], process=False)
        plate.apply_transform(pose_matrix([0, 0, 0], [tilt, 0, 0]))
        for sensor, expected in ((DEEP, seen), (steep, True)):
            lines = SimulatedLRF(sensor, {"plate": plate}).scan(p)
            valid = np.concatenate([line.valid for line in lines])
            assert bool(valid.any()) is expected, (tilt, sensor.range.max_incidence_deg)
