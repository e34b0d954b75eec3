"""The transition graph (networkx) and the transition table with the paper's counts.

Nodes are contact states (triplets, or sextuplets with the rotation); there is
one edge per distinct *case* of a transition: the same pair of states can be
realised by configurations that differ in what must be observed (DESIGN.md
section 8), and each such case is kept.  Edge attributes say whether the case
needs vision, how many translational DOFs and whether the rotation must be
observed, the group, how many realisations the enumeration found, and one
example realisation.

Example:
    >>> from apo_kb.transitions.enumerate import enumerate_transitions
    >>> from apo_kb.transitions.vocabulary import polyhedral_vocabulary
    >>> table = transition_table(enumerate_transitions(polyhedral_vocabulary()))
    >>> table.graph.number_of_nodes()
    10
"""

from __future__ import annotations

import io
import json
from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import networkx as nx

from apo_kb.transitions.enumerate import Enumeration, Realisation, StateKey
from apo_kb.transitions.groups import GroupKey, GroupNames, group_key
from apo_kb.transitions.vision import VisionNeed

__all__ = ["TransitionCase", "TransitionTable", "transition_table"]


def _label(state: StateKey) -> str:
    if len(state) == 6:
        return "({}, {}, {}; {}, {}, {})".format(*state)
    return "({}, {}, {})".format(*state)


@dataclass(frozen=True)
class TransitionCase:
    """One case of a transition: a state pair and what must be observed."""

    initial: StateKey
    """Initial state (triplet or sextuplet)."""

    final: StateKey
    """Final state."""

    observe_translations: int
    """Number of translational DOFs that go maintaining → constraining."""

    observe_rotation: bool
    """Whether the rotation goes maintaining → constraining."""

    group: GroupKey | None
    """Group key; None when no vision is needed."""

    realisations: int
    """How many (configuration, motion, new contacts) realise this case."""

    example: Realisation
    """One realisation, for the reader."""

    need: VisionNeed
    """The vision rule applied to the example."""

    @property
    def needs_vision(self) -> bool:
        """Whether this case needs vision."""
        return self.group is not None


@dataclass
class TransitionTable:
    """All cases of an enumeration, the graph, and the counts."""

    enumeration: Enumeration
    """The enumeration the table was built from."""

    cases: list[TransitionCase]
    """Every case, sorted by initial and final state."""

    graph: nx.MultiDiGraph
    """States and cases as a networkx multigraph."""

    @property
    def pairs(self) -> list[tuple[StateKey, StateKey]]:
        """Distinct (initial, final) state pairs: the transitions."""
        return sorted({(c.initial, c.final) for c in self.cases}, reverse=True)

    @property
    def vision_pairs(self) -> list[tuple[StateKey, StateKey]]:
        """Transitions with at least one case that needs vision."""
        return sorted({(c.initial, c.final) for c in self.cases if c.needs_vision}, reverse=True)

    @property
    def groups(self) -> dict[GroupKey, list[TransitionCase]]:
        """Vision-needing cases by group."""
        grouped: dict[GroupKey, list[TransitionCase]] = defaultdict(list)
        for case in self.cases:
            if case.group is not None:
                grouped[case.group].append(case)
        return dict(sorted(grouped.items(), key=lambda kv: kv[0].name))

    def counts(self) -> dict[str, int]:
        """The derived counts."""
        return {
            "states": len(self.enumeration.state_keys),
            "transitions": len(self.pairs),
            "vision": len(self.vision_pairs),
            "cases": len(self.cases),
            "vision_cases": sum(1 for c in self.cases if c.needs_vision),
            "groups": len(self.groups),
        }

    def to_dict(self, names: GroupNames) -> dict[str, Any]:
        """JSON-ready table (the ``apo-kb transitions --format json`` output)."""
        e = self.enumeration
        return {
            "analysis": e.vocabulary.name,
            "rules": e.rules.name,
            "counts": self.counts(),
            "states": [list(s) for s in e.state_keys],
            "cases": [
                {
                    "initial": list(c.initial),
                    "final": list(c.final),
                    "needs_vision": c.needs_vision,
                    "observe": {
                        "translations": c.observe_translations,
                        "translation": [
                            [float(x) for x in row] for row in c.need.observe_translation
                        ],
                        "rotation": c.observe_rotation,
                    },
                    "group": names.name(c.group),
                    "realisations": c.realisations,
                    "example": {
                        "initial": sorted(c.example.initial),
                        "motion": str(c.example.motion),
                        "stop": c.example.stop,
                        "entries": list(c.example.entries),
                    },
                }
                for c in self.cases
            ],
            "groups": {
                names.name(key): [[list(c.initial), list(c.final)] for c in cases]
                for key, cases in self.groups.items()
            },
        }

    def node_link(self) -> str:
        """The graph as node-link JSON."""
        data = nx.node_link_data(self.graph, edges="edges")
        return json.dumps(data, indent=1, sort_keys=True)

    def graphml(self) -> str:
        """The graph as a GraphML document."""
        buffer = io.BytesIO()
        nx.write_graphml(self.graph, buffer)
        return buffer.getvalue().decode("utf-8")


def transition_table(enumeration: Enumeration, names: GroupNames | None = None) -> TransitionTable:
    """Collect an enumeration's realisations into cases, and build the graph."""
    names = names or GroupNames({})
    buckets: dict[tuple[StateKey, StateKey, int, bool], list[Realisation]] = defaultdict(list)
    for r in enumeration.realisations:
        need = enumeration.needs[(r.initial, r.final)]
        key = (
            enumeration.state(r.initial),
            enumeration.state(r.final),
            len(need.observe_translation),
            need.observe_rotation,
        )
        buckets[key].append(r)
    cases = []
    for (initial, final, dims, rotation), realisations in sorted(buckets.items(), reverse=True):
        ranked = [(_simplicity_rank(r), r) for r in realisations]
        simplest = min(rank for rank, _ in ranked)
        example = min((r for rank, r in ranked if rank == simplest), key=_simplicity)
        need = enumeration.needs[(example.initial, example.final)]
        cases.append(
            TransitionCase(
                initial, final, dims, rotation, group_key(need), len(realisations), example, need
            )
        )
    graph = nx.MultiDiGraph(analysis=enumeration.vocabulary.name, rules=enumeration.rules.name)
    for state in enumeration.state_keys:
        graph.add_node(_label(state), state=json.dumps(list(state)))
    for c in cases:
        graph.add_edge(
            _label(c.initial),
            _label(c.final),
            needs_vision=c.needs_vision,
            observe_translations=c.observe_translations,
            observe_rotation=c.observe_rotation,
            group=names.name(c.group) or "",
            realisations=c.realisations,
            example=f"{sorted(c.example.initial)} {c.example.motion}",
        )
    return TransitionTable(enumeration, cases, graph)


_AXIS_MOTIONS = [(0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)]


def _simplicity(r: Realisation) -> tuple[int, int, int, str]:
    """Prefer few contacts, then insertion downwards or along an axis, rotations, the rest."""
    return (*_simplicity_rank(r), str(sorted(r.final)))


def _simplicity_rank(r: Realisation) -> tuple[int, int, int]:
    """:func:`_simplicity` without its last tie-break (the one that is costly to compute)."""
    if r.motion.kind == "rotation":
        motion = len(_AXIS_MOTIONS) + (0 if r.motion.sense > 0 else 1)
    elif r.motion.direction in _AXIS_MOTIONS:
        motion = _AXIS_MOTIONS.index(r.motion.direction)
    else:
        motion = len(_AXIS_MOTIONS) + 2
    return (len(r.initial), len(r.final), motion)
