"""A template's scan pitch: the lines its features need, and the faces no scan can measure."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from apo_kb.kb import read_catalog
from apo_kb.planning.strategy import plan
from apo_kb.primitives import kind_of
from apo_kb.sensor_geometry.features import PlannedFeature
from tests.conftest import CATALOG

GEAR_SCAN = '      scan_length_mm: "p"\n'


def _gear_catalog(tmp_path: Path, pitch: str) -> Path:
    catalog = tmp_path / "catalog"
    shutil.copytree(CATALOG, catalog)
    templates = catalog / "sensing-tasks" / "lrf-templates.yaml"
    text = templates.read_text()
    assert text.count(GEAR_SCAN) == 1
    templates.write_text(text.replace(GEAR_SCAN, GEAR_SCAN + f'      scan_pitch_mm: "{pitch}"\n'))
    return catalog


def test_the_templates_pitch_sets_the_lines_of_the_scan(tmp_path: Path) -> None:
    """The bundled gear (p = 20 mm, m = 1 mm) scans 20 mm in 11 lines 2 mm apart (the
    sensor's step); with ``scan_pitch_mm: "m / 2"`` its lines are 0.5 mm apart, 41 of
    them, over the same length, and a pitch wider than the sensor's changes nothing."""
    bundled = plan(read_catalog(CATALOG), "gear_mating_m1")
    denser = plan(read_catalog(_gear_catalog(tmp_path / "a", "m / 2")), "gear_mating_m1")
    wider = plan(read_catalog(_gear_catalog(tmp_path / "b", "5 * m")), "gear_mating_m1")
    for s, lines in ((bundled, 11), (denser, 41), (wider, 11)):
        assert s.chosen is not None
        scan = s.chosen.pose.scan
        assert len(scan) == lines
        assert float(abs(scan[-1] - scan[0]).max()) == pytest.approx(20.0)
    assert denser.feasible.scan_pitch_mm == pytest.approx(0.5)
    assert bundled.feasible.scan_pitch_mm is None


def test_a_pitch_that_is_no_length_is_a_diagnostic(tmp_path: Path) -> None:
    """The pitch is checked as the other lengths are, across the parameters' ranges."""
    from apo_kb.rules import check

    kb = read_catalog(_gear_catalog(tmp_path, "m - 1"))
    found = [d for d in check(kb) if d.code == "sensing/bound-range"]
    assert len(found) == 1
    assert found[0].pointer.endswith("/feasible_positions/scan_pitch_mm")
    assert "a length of" in found[0].message


def _face(size: float) -> PlannedFeature:
    return PlannedFeature(
        "f2",
        "shaft",
        "planar_face",
        "planar_face",
        np.array([[0.0, 0.0, 1.0]]),
        False,
        np.zeros(3),
        size,
        None,
        np.array([0.0, 0.0, 1.0]),
    )


def test_a_face_no_wider_than_twice_its_margin_says_so() -> None:
    """A generated pin's top face of 1.1 mm, with a search window of 1.3 mm and a
    margin of 0.6 mm, leaves no patch: the plan says why instead of "no laser line of
    the scan crosses it"; a 2 mm face keeps a patch and has nothing to say."""
    narrow = _face(1.1)
    why = kind_of(narrow).unmeasurable(narrow, 1.3, 0.6)
    assert "no wider than twice the margin" in why and "(1.1 mm)" in why
    wide = _face(2.0)
    assert kind_of(wide).unmeasurable(wide, 1.3, 0.6) == ""


def test_a_face_no_line_crosses_says_where_its_patch_lies() -> None:
    """The bundled pin's top face, at the azimuths where the template's scan gives it no
    point: no laser plane meets its patch, which lies beyond the scan's last plane by the
    distance the message gives (checked here on a grid of the patch's points against
    every plane).  A 1 mm face with two planes set about it, 0.05 mm clear of its patch
    on either side (their points on the scan 0.6 mm apart along the planes too, as the
    scan steps along the insertion direction, not the planes' normal), is said to lie
    between them, as far apart as the planes are; one parallel to the planes, to have
    them run along it."""
    from dataclasses import replace

    from apo_kb.primitives import ScanFrame

    s = plan(read_catalog(CATALOG), "pin_into_groove_s6")
    rejected = [c for c in s.candidates if "lies beyond the scan's last line" in c.rejected]
    assert rejected  # the template's scan stops short of the pin's top at some azimuths
    c = rejected[0]
    face = next(f for f in s.features if f.id == "f2")
    frame = ScanFrame.of(face, c.pose)
    side = float(c.rejected.split("(the ")[1].split(" mm")[0])
    miss = float(c.rejected.split("last line, ")[1].split(" mm")[0])
    grid = np.linspace(-side / 2, side / 2, 41)
    square = [a * frame.across[0] + b * frame.across[1] for a in grid for b in grid]
    points = face.centre + np.array(square)
    distance = (points[:, None, :] - c.pose.scan[None, :, :]) @ frame.plane  # point, plane
    assert not ((distance.min(axis=0) < 0) & (distance.max(axis=0) > 0)).any()  # none crossed
    assert np.abs(distance).min() == pytest.approx(miss, rel=0.01, abs=0.002)
    small = _face(1.0)
    frame = ScanFrame.of(small, c.pose)
    reach = 0.5 * float(np.abs(frame.across @ frame.plane).sum())  # the patch along the normal
    aside = np.cross(frame.plane, [0.0, 0.0, 1.0])  # the rows also step along the planes
    aside = 0.3 * aside / np.linalg.norm(aside)
    scan = np.array([k * ((reach + 0.05) * frame.plane + aside) for k in (-1.0, 1.0)])
    why = kind_of(small).uncrossed(small, replace(c.pose, scan=scan, rays_from=scan), 0.0, 0.0)
    assert f"lies between two of the scan's lines, {2 * (reach + 0.05):.3g} mm apart" in why
    # a face parallel to the laser planes: no plane runs across it
    edge_on = replace(small, normal=frame.plane, directions=frame.plane[None, :])
    why = kind_of(edge_on).uncrossed(edge_on, c.pose, 0.0, 0.0)
    assert why == "the scan's laser planes run along the face, not across it"
