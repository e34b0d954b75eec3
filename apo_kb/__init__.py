"""apo_kb: task-oriented visual sensing strategies for robot assembly (after Miura and Ikeuchi).

The public API (:mod:`apo_kb.api`, documented in ``docs/python-api.md``)::

    import apo_kb

    kb = apo_kb.load_catalog("my_catalog")      # added to the bundled catalogue
    problems = kb.validate()                    # list of Diagnostic
    strategy = apo_kb.plan(kb, "my_operation")  # a Strategy; .to_dict() is the CLI's JSON
    report = apo_kb.simulate(kb, strategy, trials=200)

Every error raised on purpose derives from :class:`ApoKbError`.
"""

from apo_kb.api import (
    Classification,
    SweepRow,
    TransitionReport,
    analyse,
    classify,
    derive_contacts,
    derive_task,
    load_catalog,
    plan,
    plan_all,
    simulate,
    sweep,
    transition_report,
)
from apo_kb.diagnostics import Diagnostic
from apo_kb.exceptions import ApoKbError, InvalidInputError
from apo_kb.instance import PlanningError
from apo_kb.kb import KnowledgeBase, default_catalog

__version__ = "0.1.0"

__all__ = [
    "ApoKbError",
    "Classification",
    "Diagnostic",
    "InvalidInputError",
    "KnowledgeBase",
    "PlanningError",
    "SweepRow",
    "TransitionReport",
    "__version__",
    "analyse",
    "classify",
    "default_catalog",
    "derive_contacts",
    "derive_task",
    "load_catalog",
    "plan",
    "plan_all",
    "simulate",
    "sweep",
    "transition_report",
]
