"""The output layer: results as text (:mod:`~apo_kb.report.text`)."""
