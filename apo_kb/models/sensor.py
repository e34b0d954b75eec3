"""The ``sensor`` file: sensor models (what a sensor observes, its range, its noise, its mount)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from apo_kb.models.common import Model, Positive, SigmaMm
from apo_kb.models.envelope import Entry
from apo_kb.models.features import FeatureKind

__all__ = ["Mount", "Noise", "Sensor", "SensorRange", "Sensors"]

MountDof = Literal["x", "y", "z", "rx", "ry", "rz"]


class SensorRange(Model):
    """Where the sensor can measure."""

    min_distance_mm: Positive
    """Closest measurable distance from the sensor along its view direction."""

    max_distance_mm: Positive
    """Farthest measurable distance."""

    fov_deg: Annotated[float, Field(gt=0, le=180, allow_inf_nan=False)]
    """Full field of view of the camera, across the laser line."""

    slit_width_mm: Positive | None = None
    """Laser range finder: length of the laser line at the middle of the range."""

    working_area_mm: Annotated[list[Positive], Field(min_length=2, max_length=2)] | None = None
    """Laser range finder: the part of the slit (along, across) where measured points are kept."""

    scan_pitch_mm: Positive | None = None
    """Laser range finder: the largest step between two laser lines of a scan.  A scan is
    at least 11 lines; a longer one takes as many more as keep its lines this close, so
    that a larger part is sampled as densely as a small one (default: 11 lines whatever
    the scan's length)."""

    max_incidence_deg: Annotated[float, Field(gt=0, lt=90, allow_inf_nan=False)] = 60.0
    """Steepest angle between the laser and a surface normal that still gives a point."""

    @model_validator(mode="after")
    def _ordered(self) -> SensorRange:
        if self.min_distance_mm >= self.max_distance_mm:
            raise ValueError("min_distance_mm must be less than max_distance_mm")
        return self


class Noise(Model):
    """Measurement uncertainty: independent Gaussian errors, one standard deviation each."""

    model: Literal["gaussian"] = "gaussian"
    """The noise model; only independent Gaussian noise is supported."""

    sigma_range_mm: SigmaMm
    """Along the view direction (depth)."""

    sigma_lateral_mm: SigmaMm
    """Across the view direction (along the laser line)."""


class Mount(Model):
    """How the sensor is moved."""

    manipulator: str
    """Name of the manipulator carrying the sensor."""

    dof: Annotated[list[MountDof], Field(min_length=1, max_length=6)]
    """Degrees of freedom of the mount (the paper's LRF arm: x, y, z, rz)."""

    body_size_mm: Annotated[list[Positive], Field(min_length=3, max_length=3)]
    """Size of the sensor body as a box (x across the slit, y along it, z along the view)."""


class Sensor(Entry):
    """A sensor model (the paper's section 4.1)."""

    type: Literal["laser_range_finder", "camera"]
    """The kind of sensor."""

    observes: Annotated[list[FeatureKind], Field(min_length=1)]
    """Feature kinds the sensor can observe."""

    range: SensorRange
    """Working range."""

    noise: Noise
    """Measurement uncertainty."""

    baseline_mm: Positive | None = None
    """Laser range finder: distance between the laser and the camera."""

    mount: Mount
    """The mount."""


class Sensors(Model):
    """A file of sensor models."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["sensor"]
    """Always ``sensor``."""

    entries: list[Sensor]
    """The sensors."""
