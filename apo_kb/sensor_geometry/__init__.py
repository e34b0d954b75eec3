"""The sensor-geometry layer: what a scan from a sensor pose sees of a feature.

Below both the planner (``planning/``), which checks and ranks candidate poses, and the
simulated execution (``sensing/``), which scans the displaced scene from them, so that
neither imports the other for it (docs/architecture.md):

* :mod:`~apo_kb.sensor_geometry.features` — features placed in the task frame, and the
  windows, spans and patches a measurement uses;
* :mod:`~apo_kb.sensor_geometry.pose` — a sensor pose, its scan and its working area;
* :mod:`~apo_kb.sensor_geometry.samples` — where a scan's laser planes cross a feature;
* :mod:`~apo_kb.sensor_geometry.scene` — the scene's meshes, collision checking and ray
  casting.
"""
