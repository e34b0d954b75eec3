"""Planning: instantiation, feature selection, candidates, evaluation, selection."""
