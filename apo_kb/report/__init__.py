"""The output layer: results as text (:mod:`~apo_kb.report.text`), as JSON and YAML
(:mod:`~apo_kb.report.structured`) and as SVG figures (:mod:`~apo_kb.report.svg`).  The
CLI and the docs site print through it; nothing here computes a result."""
