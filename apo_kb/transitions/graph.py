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
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from apo_kb.transitions.enumeration import MOTIONS, Enumeration, Motion, Realisation, StateKey
from apo_kb.transitions.groups import GroupKey, GroupNames, group_key
from apo_kb.transitions.vision import VisionNeed

if TYPE_CHECKING:
    import networkx as nx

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

    names: GroupNames
    """The group letters, for the graph's edges."""

    @cached_property
    def graph(self) -> nx.MultiDiGraph:
        """States and cases as a networkx multigraph (built when first read)."""
        import networkx as nx

        e = self.enumeration
        graph = nx.MultiDiGraph(analysis=e.vocabulary.name, rules=e.rules.name)
        for state in e.state_keys:
            graph.add_node(_label(state), state=json.dumps(list(state)))
        for c in self.cases:
            graph.add_edge(
                _label(c.initial),
                _label(c.final),
                needs_vision=c.needs_vision,
                observe_translations=c.observe_translations,
                observe_rotation=c.observe_rotation,
                group=self.names.name(c.group) or "",
                realisations=c.realisations,
                example=f"{sorted(c.example.initial)} {c.example.motion}",
            )
        return graph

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
        import networkx as nx

        data = nx.node_link_data(self.graph, edges="edges")
        return json.dumps(data, indent=1, sort_keys=True)

    def graphml(self) -> str:
        """The graph as a GraphML document."""
        import networkx as nx

        buffer = io.BytesIO()
        nx.write_graphml(self.graph, buffer)
        return buffer.getvalue().decode("utf-8")


def transition_table(enumeration: Enumeration, names: GroupNames | None = None) -> TransitionTable:
    """Collect an enumeration's realisations into cases (on its arrays, all at once)."""
    names = names or GroupNames({})
    e, rows = enumeration, enumeration.columns
    pairs, states = e.pairs, e.states
    dims = pairs.translations[rows.pair]
    rotation = pairs.rotation[rows.pair].astype(np.int64)
    count = int(states.max()) + 1 if len(states) else 1
    # a case: the two states, the translations to observe (at most 3) and the rotation
    code = ((states[rows.initial] * count + states[rows.final]) * 4 + dims) * 2 + rotation
    _, case_of, realisations = np.unique(code, return_inverse=True, return_counts=True)
    sizes = np.array([len(c) for c in e.configurations], dtype=np.int64)
    spelled = [str(sorted(c)) for c in e.configurations]
    spelling = np.empty(len(spelled), dtype=np.int64)
    spelling[sorted(range(len(spelled)), key=spelled.__getitem__)] = np.arange(len(spelled))
    # per case, the simplest realisation: fewest contacts before, then after, the motion's
    # rank, the final contacts' ids, and the first found on ties
    order = np.lexsort(
        (
            np.arange(len(code)),
            spelling[rows.final],
            _MOTION_RANKS[rows.motion],
            sizes[rows.final],
            sizes[rows.initial],
            case_of,
        )
    )
    ordered = case_of[order]
    examples = order[np.r_[True, ordered[1:] != ordered[:-1]]] if len(order) else order
    cases = []
    for k, row in enumerate(examples.tolist()):
        example = e.realisation(row)
        need = e.need(int(rows.pair[row]))
        cases.append(
            TransitionCase(
                e.state(example.initial),
                e.state(example.final),
                int(dims[row]),
                bool(rotation[row]),
                group_key(need),
                int(realisations[k]),
                example,
                need,
            )
        )
    cases.sort(
        key=lambda c: (c.initial, c.final, c.observe_translations, c.observe_rotation),
        reverse=True,
    )
    return TransitionTable(enumeration, cases, names)


_AXIS_MOTIONS = [(0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)]


def _motion_rank(motion: Motion) -> int:
    """Prefer insertion downwards or along an axis, then rotations, then the rest."""
    if motion.kind == "rotation":
        return len(_AXIS_MOTIONS) + (0 if motion.sense > 0 else 1)
    if motion.direction in _AXIS_MOTIONS:
        return _AXIS_MOTIONS.index(motion.direction)
    return len(_AXIS_MOTIONS) + 2


_MOTION_RANKS = np.array([_motion_rank(m) for m in MOTIONS], dtype=np.int64)
"""Per motion of :data:`MOTIONS`, its rank in the choice of a case's example: after
fewer contacts before, then after, then by this rank, then by the final contacts' ids."""
