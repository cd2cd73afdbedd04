"""The declared minimum versions, as pins: every ``name>=X.Y`` of pyproject.toml's ``dependencies`` and of its
``test`` extra, pinned to that release series (``numpy>=1.23`` -> ``numpy==1.23.*``, ``pytest>=7`` ->
``pytest==7.0.*``: its bug-fix releases, which are the ones built for today's Python), one a line. Used by
.ci/floors."""
import re
import sys
from pathlib import Path

text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()


def block(name):
    m = re.search(rf"^{name}\s*=\s*\[(.*?)\]\s*(?:#.*)?$", text, flags=re.M | re.S)
    if m is None:
        sys.exit(f"pyproject.toml: no {name} list")
    return re.findall(r'"([^"]+)"', m.group(1))


for req in block("dependencies") + block("test"):
    m = re.fullmatch(r"([A-Za-z0-9_.-]+(?:\[[^\]]+\])?)\s*>=\s*([0-9][0-9.]*)", req)
    if m is None:
        sys.exit(f"pyproject.toml: '{req}' has no plain >= floor")
    floor = m.group(2) if "." in m.group(2) else m.group(2) + ".0"     # pytest>=7: the 7.0 series
    print(f"{m.group(1)}=={floor}.*")
