"""The library's front door: what every ``apo-kb`` command does, as one function each.

The CLI (:mod:`apo_kb.cli`) is a layer over these functions; each result's ``to_dict()``
is what the command prints with ``--format json`` (``simulate`` wraps its results in
``{"seed", "trials", "instances": [...]}``; ``analyse`` adds the ``path`` it was given).
Every error raised on purpose derives from :class:`~apo_kb.exceptions.ApoKbError`.

The geometry stack (trimesh, Embree, fcl) is imported only by the functions that need
it, so that loading and validating a catalogue starts quickly.

Example:
    >>> import apo_kb
    >>> kb = apo_kb.load_catalog()
    >>> kb.validate()
    []
    >>> strategy = apo_kb.plan(kb, "peg_in_hole_r5")
    >>> strategy.template, round(strategy.chosen.probability, 3)
    ('lrf_round_peg_into_hole', 0.507)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from apo_kb.exceptions import ApoKbError, InvalidInputError
from apo_kb.kb import KnowledgeBase, default_catalog, read_catalog

if TYPE_CHECKING:
    from apo_kb.cluster import Dask
    from apo_kb.contact import ContactAnalysis
    from apo_kb.contact.elements import HalfArc
    from apo_kb.derivation.contacts import DerivedContacts
    from apo_kb.derivation.task import DerivedTask
    from apo_kb.instance import PlanningError
    from apo_kb.models.contact_configuration import ContactConfiguration
    from apo_kb.models.scene import Scene
    from apo_kb.planning.strategy import Strategy
    from apo_kb.sensing.outcome import Simulation
    from apo_kb.sensor_geometry.scene import SceneGeometry
    from apo_kb.transitions.graph import TransitionTable
    from apo_kb.transitions.groups import GroupNames
    from apo_kb.transitions.vision import VisionNeed

__all__ = [
    "Classification",
    "SweepRow",
    "TransitionReport",
    "analyse",
    "classify",
    "derive_contacts",
    "derive_task",
    "load_catalog",
    "plan",
    "plan_all",
    "simulate",
    "sweep",
    "transition_report",
]


def load_catalog(
    *paths: str | Path, bundled: bool = True, mesh_roots: Sequence[str | Path] = ()
) -> KnowledgeBase:
    """Load catalogue folders or single YAML files, added to the bundled catalogue unless
    ``bundled=False``.

    Loading never raises for bad input: problems are in :attr:`KnowledgeBase.diagnostics`,
    and :meth:`KnowledgeBase.validate` adds those of the cross-entry rules.
    ``mesh_roots`` are further folders that scene meshes may lie in (by default only the
    catalogue's own folders).

    Raises:
        ApoKbError: ``bundled=False`` and no path was given.

    Example:
        >>> sorted(load_catalog().instances)[:2]
        ['block_along_wall_w20', 'block_into_hole_w20']
    """
    named = [Path(p) for p in paths]
    if bundled:
        named.insert(0, default_catalog())
    if not named:
        raise ApoKbError("nothing to load: name a catalogue, or keep the bundled one")
    return read_catalog(*named, mesh_roots=[Path(p) for p in mesh_roots])


def plan(
    kb: KnowledgeBase,
    instance_id: str,
    *,
    scratch: bool = False,
    sensor: str | None = None,
    evaluator: str = "success-probability",
) -> Strategy:
    """Plan the sensing strategy of one task instance of ``kb``: the matching
    sensing task models bound to its dimensions, or the features chosen from scratch
    (``scratch=True``, or when no template matches); candidate poses checked against the
    scene and ranked by ``evaluator``.  ``sensor`` plans with that sensor instead of the
    instance's; ``"any"`` plans with every sensor of the catalogue and returns the best
    predicted strategy (as does an instance that lists the ``sensors`` of its cell), the
    others in ``strategy.sensors_compared``.

    A strategy with no feasible pose is returned, not raised: ``strategy.chosen`` is None
    and its candidates say why each was rejected.

    Raises:
        PlanningError: the task instance cannot be planned (unknown id, no vision needed, an
            empty feasible set, unreadable scene geometry); the message says why.
    """
    from apo_kb.planning.strategy import plan as plan_strategy

    return plan_strategy(kb, instance_id, scratch=scratch, evaluator=evaluator, sensor=sensor)


def plan_all(
    kb: KnowledgeBase,
    instance_ids: Sequence[str],
    *,
    jobs: int = 1,
    scratch: bool = False,
    sensor: str | None = None,
    evaluator: str = "success-probability",
    dask: Dask | None = None,
) -> list[Strategy | PlanningError]:
    """:func:`plan` for each task instance, in order, in ``jobs`` worker processes, or on
    the workers of the Dask cluster ``dask`` (an address, ``"local"`` for a local cluster
    of ``jobs`` workers, or a ``distributed.Client``: :mod:`apo_kb.cluster`): each
    result is the strategy, or the :class:`~apo_kb.instance.PlanningError` that says why
    the instance cannot be planned.  Instances of one scene share its geometry, built
    once.  The strategies are the same wherever they are planned, but
    those planned in workers come back without their scene geometry (it does not cross
    processes): :func:`simulate` and the plan's figure need a strategy planned here.

    Raises:
        ClusterError: ``dask`` is given but dask.distributed is not installed, or its
            scheduler does not answer.
    """
    from apo_kb.instance import PlanningError
    from apo_kb.parallel import shared_map
    from apo_kb.planning.strategy import plan as plan_strategy

    geometries = _built_geometries(kb, instance_ids)  # once per scene, before any fork
    elsewhere = jobs > 1 or dask is not None  # planned in other processes

    def one(instance_id: str) -> Strategy | PlanningError:
        geometry = geometries.get(instance_id)
        try:
            s = plan_strategy(
                kb,
                instance_id,
                scratch=scratch,
                sensor=sensor,
                evaluator=evaluator,
                geometry=geometry,
            )
        except PlanningError as error:
            return error
        if elsewhere:
            s.geometry = None  # meshes and all: too much to send back for every plan
        return s

    return list(shared_map(one, instance_ids, jobs, dask))


def _built_geometries(kb: KnowledgeBase, instance_ids: Sequence[str]) -> dict[str, SceneGeometry]:
    """Instance id → the geometry of its scene, built once per scene in this process, before
    workers fork (a worker that builds a ray caster can hang: :mod:`apo_kb.parallel`).  An
    instance whose scene's geometry cannot be built is left out: planning it says why."""
    from apo_kb.sensor_geometry.scene import SceneGeometryError, scene_geometry

    scenes: dict[str, SceneGeometry | None] = {}
    built: dict[str, SceneGeometry] = {}
    for instance_id in instance_ids:
        entry = kb.instances.get(instance_id)
        scene = entry.value.scene if entry is not None else None
        if scene is None or scene not in kb.scenes:
            continue
        if scene not in scenes:
            try:
                scenes[scene] = scene_geometry(kb, scene).build()
            except SceneGeometryError:
                scenes[scene] = None
        geometry = scenes[scene]
        if geometry is not None:
            built[instance_id] = geometry
    return built


def simulate(
    kb: KnowledgeBase,
    strategy: Strategy,
    *,
    trials: int,
    seed: int = 0,
    candidates: int = 1,
    max_observations: int = 3,
    ray_phase: bool = True,
    progress: Callable[[int, int], None] | None = None,
    jobs: int = 1,
    first_trial: int = 0,
    dask: Dask | None = None,
) -> Simulation:
    """Execute a planned strategy in simulation: ``trials`` Monte Carlo trials of its chosen
    pose and of up to ``candidates - 1`` runners-up, each as a single shot and as the
    observe–adjust–insert loop of up to ``max_observations`` scans.  The same seed gives
    the same result; ``progress(done, total)`` is called after every trial.  ``jobs``
    worker processes share the trials, with the same result as one; the trials are
    numbered from ``first_trial``, so that runs of ``0..n-1`` and ``n..2n-1`` add up to
    one run of ``2n`` (trial ``k`` of the ``i``-th candidate draws from a generator seeded
    by ``(seed, i, k)``).  ``dask`` runs the trials on the workers of a Dask cluster
    instead (an address, ``"local"``, or a ``distributed.Client``: :mod:`apo_kb.cluster`),
    with the same result.

    Raises:
        PlanningError: the strategy was not planned against scene geometry.
        ClusterError: ``dask`` is given but dask.distributed is not installed, or its
            scheduler does not answer.
    """
    from apo_kb.sensing.simulate import simulate as run

    return run(
        kb,
        strategy,
        trials=trials,
        seed=seed,
        candidates=candidates,
        max_observations=max_observations,
        ray_phase=ray_phase,
        progress=progress,
        jobs=jobs,
        first_trial=first_trial,
        dask=dask,
    )


@dataclass(frozen=True)
class SweepRow:
    """One value of a swept dimension and the azimuths it leaves feasible."""

    value: float
    """The dimension's value."""

    theta_range_deg: tuple[float, float] | None
    """The template's range of azimuth (None when the task instance could not be planned)."""

    feasible_deg: list[tuple[float, float]]
    """The collision-free, visible azimuths as closed intervals."""

    error: str | None = None
    """Why the task instance could not be planned with this value (None when it could)."""


def sweep(
    kb: KnowledgeBase, instance_id: str, dimension: str, values: Sequence[float]
) -> list[SweepRow]:
    """Plan one task instance again for each value of one dimension and say which azimuths stay
    feasible (the paper's Fig. 8: the feasible theta against the radius).

    Raises:
        PlanningError: the task instance is unknown or has no dimension ``dimension``.
    """
    from apo_kb.instance import PlanningError
    from apo_kb.planning.candidates import THETA_STEP_DEG
    from apo_kb.planning.strategy import plan as plan_strategy
    from apo_kb.planning.strategy import theta_intervals

    rows = []
    for value in values:
        try:
            s = plan_strategy(kb, instance_id, dimensions={dimension: value})
        except PlanningError as error:
            rows.append(SweepRow(value, None, [], str(error)))
            continue
        low, high = s.feasible.theta_deg
        rows.append(SweepRow(value, (low, high), theta_intervals(s, THETA_STEP_DEG)))
    return rows


@dataclass(frozen=True)
class TransitionReport:
    """The enumerated transitions of a vocabulary, classified, beside the paper's counts."""

    table: TransitionTable
    """The cases, the graph and the counts."""

    names: GroupNames
    """The paper's group letters and names (from the catalogue's paper reference)."""

    paper: dict[str, int | None]
    """The paper's counts for this vocabulary (empty without a paper reference)."""

    def to_dict(self) -> dict[str, Any]:
        """What ``apo-kb transitions --format json`` prints."""
        return {**self.table.to_dict(self.names), "paper": self.paper}


def transition_report(
    kb: KnowledgeBase,
    *,
    extended: bool = False,
    arc: HalfArc = "open",
    rich: bool = False,
    rules: str = "physical",
) -> TransitionReport:
    """Enumerate the contact-state transitions of the polyhedral vocabulary (or the
    extended one, with ``arc`` and ``rich``) under the rule set ``rules``, classify each
    by the vision rule and group them (the paper's Tables 1 and 2).

    Raises:
        ApoKbError: ``rich`` without ``extended``, or an unknown rule set.
    """
    from apo_kb.facts import group_names, paper_reference
    from apo_kb.transitions.enumerate import RULE_SETS, enumerate_transitions
    from apo_kb.transitions.graph import transition_table
    from apo_kb.transitions.vocabulary import extended_vocabulary, polyhedral_vocabulary

    if rich and not extended:
        raise ApoKbError("rich goes with extended")
    if rules not in RULE_SETS:
        raise ApoKbError(f"no rule set {rules!r} (there are {', '.join(sorted(RULE_SETS))})")
    vocab = extended_vocabulary(arc, rich=rich) if extended else polyhedral_vocabulary()
    names = group_names(kb)
    table = transition_table(enumerate_transitions(vocab, RULE_SETS[rules]), names)
    ref = paper_reference(kb)
    paper: dict[str, int | None] = {}
    if ref is not None:
        paper = (ref.value.extended if extended else ref.value.polyhedral).model_dump()
    return TransitionReport(table, names, paper)


def analyse(configuration: str | Path | ContactConfiguration) -> ContactAnalysis:
    """The DOF sextuplet of a contact configuration and its subspaces (maintaining,
    detaching, constraining), from a ``contact-configuration`` file or model.

    Raises:
        InvalidInputError: the file or model has problems (``error.diagnostics``: each with
            file, line, column, code and JSON pointer).

    Example:
        >>> analyse(default_catalog() / "configurations" / "peg_in_round_hole.yaml").sextuplet
        (1, 0, 2, 1, 0, 0)
    """
    from apo_kb.contact import analyse as analyse_contacts
    from apo_kb.contact_sets import contact_set_of, load_configuration

    if isinstance(configuration, str | Path):
        loaded = load_configuration(Path(configuration), str(configuration))
        contacts, problems = loaded.contacts, loaded.diagnostics
    else:
        contacts, problems = contact_set_of(configuration)
    if contacts is None or problems:
        raise InvalidInputError(f"the contact configuration {configuration}", problems)
    return analyse_contacts(contacts)


@dataclass(frozen=True)
class Classification:
    """A transition between two contact configurations under the vision rule."""

    need: VisionNeed
    """The DOF changes, what to observe, and whether vision is needed."""

    group: str | None
    """The paper's group letter of the transition (None when it needs no vision or the
    catalogue's paper reference does not name it)."""

    def to_dict(self) -> dict[str, Any]:
        """What ``apo-kb classify --format json`` prints."""
        return {**self.need.to_dict(), "group": self.group}


def classify(
    initial: str | Path | ContactConfiguration | ContactAnalysis,
    final: str | Path | ContactConfiguration | ContactAnalysis,
    *,
    kb: KnowledgeBase | None = None,
) -> Classification:
    """Apply the vision rule to the transition from ``initial`` to ``final`` (files, models
    or analyses): a DOF that goes from maintaining to constraining must be observed.  The
    group letters come from ``kb``'s paper reference (default: the bundled catalogue's).

    Raises:
        InvalidInputError: a configuration has problems.

    Example:
        >>> folder = default_catalog() / "configurations"
        >>> c = classify(folder / "peg_free.yaml", folder / "peg_in_round_hole.yaml")
        >>> c.need.needs_vision, c.group
        (True, 'd')
    """
    from apo_kb.contact import ContactAnalysis
    from apo_kb.facts import group_names
    from apo_kb.transitions.groups import group_key
    from apo_kb.transitions.vision import classify as vision_rule

    def analysed(c: str | Path | ContactConfiguration | ContactAnalysis) -> ContactAnalysis:
        return c if isinstance(c, ContactAnalysis) else analyse(c)

    need = vision_rule(analysed(initial), analysed(final))
    names = group_names(kb if kb is not None else _bundled())
    return Classification(need, names.name(group_key(need)))


@lru_cache(maxsize=1)
def _bundled() -> KnowledgeBase:
    return read_catalog(default_catalog())


def _scene_source(
    scene: str | Path, entry: str | None, kb: KnowledgeBase | None, mesh_roots: Sequence[Path]
) -> tuple[Scene, Path | None]:
    """The scene a file (with ``entry`` when it holds several) or a catalogue id names,
    and the folder its mesh paths are relative to."""
    from apo_kb.sensor_geometry.scene import SceneGeometryError, scene_geometry

    path = Path(scene)
    if path.is_file() or str(scene).endswith((".yaml", ".yml")):
        source = read_catalog(path, mesh_roots=list(mesh_roots))
        problems = [d for d in source.diagnostics if d.severity == "error"]
        if problems:
            raise InvalidInputError(f"the scene file {path}", problems)
        found = source
    else:
        found = kb if kb is not None else _bundled()
        entry = entry or str(scene)
    ids = sorted(found.scenes)
    if entry is None:
        if len(ids) != 1:
            raise ApoKbError(
                f"{path} holds {len(ids)} scenes ({', '.join(ids) or 'none'}): name one"
            )
        entry = ids[0]
    if entry not in found.scenes:
        from apo_kb.diagnostics import did_you_mean

        raise ApoKbError(
            f"no scene {entry!r} (there are {', '.join(ids) or 'none'}){did_you_mean(entry, ids)}"
        )
    try:
        geometry = scene_geometry(found, entry)
    except SceneGeometryError as error:
        raise ApoKbError(str(error)) from error
    return geometry.scene, geometry.folder


def derive_contacts(
    scene: str | Path,
    object_id: str,
    *,
    entry: str | None = None,
    carries: Sequence[str] = (),
    tolerance_mm: float | None = None,
    reference_point: Sequence[float] | None = None,
    rotation_axis: Sequence[float] = (0.0, 0.0, 1.0),
    kb: KnowledgeBase | None = None,
    mesh_roots: Sequence[str | Path] = (),
) -> DerivedContacts:
    """The contact configuration of ``object_id`` (and the objects it ``carries``) against
    every other object of a scene but its robots, derived from the shapes and meshes
    (:mod:`apo_kb.derivation.contacts`).  ``scene`` is a scene file (``entry`` picks one
    of its scenes) or the id of a scene of ``kb`` (default: the bundled catalogue).

    Raises:
        InvalidInputError: the scene file has problems.
        ApoKbError: no such scene or object; a mesh that is unreadable, open, inverted or
            repeats triangles; parts that overlap as posed.

    Example:
        >>> found = derive_contacts("wall_cell", "block")
        >>> [c.label for c in found.configuration.contacts], analyse(found.configuration).sextuplet
        (['block-wall face'], (2, 1, 0, 0, 0, 1))
    """
    from apo_kb.derivation.contacts import derive_contacts as derive

    model, folder = _scene_source(scene, entry, kb, [Path(p) for p in mesh_roots])
    return derive(
        model,
        object_id,
        carries=carries,
        folder=folder,
        tolerance_mm=tolerance_mm,
        reference_point=reference_point,
        rotation_axis=rotation_axis,
    )


def derive_task(
    scene: str | Path,
    object_id: str,
    *,
    approach: Sequence[float],
    entry: str | None = None,
    kb: KnowledgeBase | None = None,
    mesh_roots: Sequence[str | Path] = (),
    **options: Any,
) -> DerivedTask:
    """From a scene as assembled and the approach direction: the contact states on the way
    in, their transitions under the vision rule, and a draft task model (unless one of
    ``kb``'s matches) and task instance with dimensions and clearance measured from the
    geometry (:mod:`apo_kb.derivation.task`; ``options`` are that ``derive_task``'s:
    ``carries``, ``tolerance_mm``, ``task_id``, ``family``, ``sensor``,
    ``back_off_mm``, ``clearance_mm``, ``uncertainty``).  ``scene`` is as for
    :func:`derive_contacts`; ``kb`` also holds the task models that may match (default:
    the bundled catalogue).

    Raises:
        InvalidInputError: the scene file has problems.
        ApoKbError: as :func:`derive_contacts`, and an approach that changes no contact.
    """
    from apo_kb.derivation.task import derive_task as derive

    catalogue = kb if kb is not None else _bundled()
    model, folder = _scene_source(scene, entry, catalogue, [Path(p) for p in mesh_roots])
    return derive(model, object_id, approach=approach, kb=catalogue, folder=folder, **options)
