"""Helpers for the site tests: building into a temporary folder, finding links."""

from __future__ import annotations

import re
from pathlib import Path

LINK = re.compile(r'(?:href|src)="([^"]+)"')


def local_links(site: Path) -> list[tuple[Path, str, Path]]:
    """Every local href/src in the site's HTML: (page, link, resolved target)."""
    found = []
    for page in sorted(site.rglob("*.html")):
        for link in LINK.findall(page.read_text()):
            if link.startswith(("http:", "https:", "mailto:", "#", "data:")):
                continue
            target = (page.parent / link.split("#")[0]).resolve()
            found.append((page, link, target))
    return found
