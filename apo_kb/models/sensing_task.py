"""The ``sensing-task-model`` file: abstract sensing task models, parameterised templates."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from apo_kb.limits import LIMITS
from apo_kb.models.common import Expression, FiniteFloat, Id, Model, RefTo, Vec3
from apo_kb.models.envelope import Entry
from apo_kb.models.sensor import DepthCamera, SensorType, SlitLaser
from apo_kb.models.task_model import Sextuplet, ShapeFamily

__all__ = [
    "Bounds",
    "FeasiblePositions",
    "Feature",
    "Observe",
    "Parameter",
    "SensingTaskModel",
    "SensingTaskModels",
    "span_problem",
    "value_problem",
]


class Parameter(Model):
    """A template parameter, bound at planning time to a dimension of the instance."""

    dimension: Id
    """Name of the instance's dimension that gives the value."""

    min: FiniteFloat
    """Smallest value the template is valid for."""

    max: FiniteFloat
    """Largest value the template is valid for."""

    @model_validator(mode="after")
    def _ordered(self) -> Parameter:
        if self.min > self.max:
            raise ValueError("min must not exceed max")
        return self


class Observe(Model):
    """The DOFs to observe."""

    translation: list[Vec3]
    """Directions spanning the translational DOFs to observe (empty: none)."""

    rotation: bool
    """Whether the rotation about the vertical must be observed."""

    rotation_lever_mm: Expression | None = None
    """When the rotation is observed: the radius at which an angular error becomes a
    positional one at the mating faces (the clearance in rotation is clearance / lever)."""

    @model_validator(mode="after")
    def _lever_with_rotation(self) -> Observe:
        if self.rotation and self.rotation_lever_mm is None:
            raise ValueError("an observed rotation needs 'rotation_lever_mm'")
        return self


class Feature(Model):
    """One feature of the feature set, with the geometry its primitive needs."""

    id: Id
    """Name of the feature (the paper's ``e1``, ``f2``)."""

    primitive: Annotated[Id, RefTo("sensing-primitive")]
    """The sensing primitive that observes it."""

    on: Id
    """The task model slot the feature belongs to."""

    direction: Vec3 | None = None
    """Straight edge: the edge direction."""

    plane_normal: Vec3 | None = None
    """Straight or circular edge: normal of the plane it lies in; planar face: its normal."""

    axis: Vec3 | None = None
    """Cylindrical face: its axis."""

    at_mm: Annotated[list[Expression], Field(min_length=3, max_length=3)] = ["0", "0", "0"]
    """Centre of the feature in the task frame (origin at the mating point, z up)."""

    size_mm: Expression
    """Length of a straight edge, radius of a circular edge or cylindrical face, side of a
    planar face patch."""


class Bounds(Model):
    """A range given by two expressions over the parameters."""

    min: Expression
    """Lower bound."""

    max: Expression
    """Upper bound."""


class FeasiblePositions(Model):
    """The feasible sensor positions, as functions of the parameters (the paper's Fig. 8)."""

    theta_deg: Bounds
    """Angle of the laser about the vertical, measured from the task's x axis."""

    standoff_mm: Bounds
    """Distance from the sensor to the features along its view direction."""

    elevation_deg: Bounds
    """Angle of the view direction below the horizontal."""

    scan_length_mm: Expression
    """How far the sensor moves, parallel to the insertion direction, while it measures."""

    scan_pitch_mm: Expression | None = None
    """The largest step between two laser lines of the scan that the features need (a
    slit laser only): the scan steps the smaller of this and the sensor's own
    ``scan_pitch_mm``, and takes at least 11 lines.  Tie it to the smallest feature, so
    that a smaller part is crossed by as many lines as a larger one."""


class SensingTaskModel(Entry):
    """An abstract sensing task model: what to observe, with what, from where."""

    sensor_type: SensorType | None = None
    """The type of sensor the template is for (every sensor of that type)."""

    sensor: Annotated[Id, RefTo("sensor")] | None = None
    """The one sensor the template is for, instead of a type."""

    group: Annotated[str, Field(pattern=r"^([a-f]|[0-3]t(-[mdc]-[mdc])?)$")]
    """The transition group (a Fig. 5 letter, or a derived group name)."""

    shape_family: ShapeFamily
    """Shape of the manipulated object the template is parameterised for."""

    task_models: Annotated[list[Annotated[Id, RefTo("task-model")]], Field(min_length=1)]
    """The abstract task models the template serves."""

    sextuplet_change: Annotated[list[Sextuplet], Field(min_length=2, max_length=2)]
    """Sextuplets before and after; must be its task models'."""

    observe: Observe
    """DOFs to observe; must be what the vision rule gives for its task models."""

    parameters: Annotated[dict[Id, Parameter], Field(max_length=LIMITS.template_parameters)] = {}
    """Named parameters of the expressions below."""

    features: Annotated[list[Feature], Field(min_length=1)]
    """The feature set; the directions its primitives measure must span ``observe``."""

    feasible_positions: FeasiblePositions
    """The feasible sensor position set, as a function of the parameters."""

    @model_validator(mode="after")
    def _one_sensor(self) -> SensingTaskModel:
        if (self.sensor_type is None) == (self.sensor is None):
            raise ValueError("give either sensor_type or sensor (the one the template is for)")
        return self

    def serves(self, sensor: SlitLaser | DepthCamera) -> bool:
        """Whether the template is for ``sensor`` (its type, or that sensor)."""
        return sensor.type == self.sensor_type or sensor.id == self.sensor

    def sensor_text(self) -> str:
        """What the template is for, for messages: ``sensor type 'slit-laser'`` or
        ``sensor 'lrf'``."""
        if self.sensor_type is not None:
            return f"sensor type {self.sensor_type!r}"
        return f"sensor {self.sensor!r}"


class SensingTaskModels(Model):
    """A file of sensing task models."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["sensing-task-model"]
    """Always ``sensing-task-model``."""

    entries: list[SensingTaskModel]
    """The templates."""


_LENGTH_FIELDS = frozenset(
    {"standoff_mm", "scan_length_mm", "scan_pitch_mm", "size_mm", "rotation_lever_mm"}
)
"""Fields of a template whose expressions give a length in millimetres."""


def _field(pointer: str) -> str:
    """The field an expression belongs to: the last pointer token that is not a bound
    (``min``, ``max``) or a list index."""
    tokens = [t for t in pointer.split("/") if t and t not in ("min", "max") and not t.isdigit()]
    return tokens[-1] if tokens else ""


def value_problem(pointer: str, value: float) -> str | None:
    """Why the value of a template's expression at ``pointer`` is physically impossible,
    or None when it is in range.

    Example:
        >>> value_problem("/feasible_positions/elevation_deg/max", 120.0)
        'an elevation of 120°, beyond ±90°'
        >>> value_problem("/features/0/size_mm", 2.0) is None
        True
    """
    shortest, longest = LIMITS.length_mm
    field = _field(pointer)
    if field == "elevation_deg":
        return None if -90 <= value <= 90 else f"an elevation of {value:g}°, beyond ±90°"
    if field == "theta_deg":
        limit = 2 * LIMITS.theta_span_deg
        return None if abs(value) <= limit else f"an azimuth of {value:g}°, beyond ±{limit:g}°"
    if field in _LENGTH_FIELDS:
        if shortest <= value <= longest:
            return None
        return f"a length of {value:g} mm, outside {shortest:g} to {longest:g} mm"
    if abs(value) > longest:  # a position (at_mm)
        return f"a coordinate of {value:g} mm, beyond ±{longest:g} mm"
    return None


def span_problem(low: float, high: float) -> str | None:
    """Why an azimuth range ``[low, high]`` is not usable (None: it is)."""
    if high - low > LIMITS.theta_span_deg:
        return f"the azimuth range spans {high - low:g}°, more than {LIMITS.theta_span_deg:g}°"
    return None
