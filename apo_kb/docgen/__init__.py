"""The generated HTML catalogue: jinja2 templates, view models and SVG figures."""

from apo_kb.docgen.build import BuildResult, build_site

__all__ = ["BuildResult", "build_site"]
