"""apo_kb: task-oriented visual sensing strategies for robot assembly (after Miura and Ikeuchi)."""

__version__ = "0.1.0"
