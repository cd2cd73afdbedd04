"""In Jupyter a Model shows its schematic (``_repr_svg_``) and a Result its summary with units and its
plots (``_repr_html_``): what the command line prints and draws."""
from __future__ import annotations

import base64
import re

import pytest

import springnet
from springnet.io.units import human


@pytest.mark.parametrize("name", ["sls", "nafion", "dmt_garcia"])
def test_model_shows_its_schematic(name):
    m = springnet.load(name)
    svg = m._repr_svg_()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    if m.network is not None:
        for el in m.network.elements:
            assert el.label in svg                         # every element labelled in the drawing


def test_model_that_cannot_be_drawn_falls_back_to_its_text(monkeypatch):
    from springnet import diagram
    from springnet.errors import SpringnetError

    def refuse(model, **kw):
        raise SpringnetError("cannot draw")
    monkeypatch.setattr(diagram, "draw", refuse)
    assert springnet.load("sls")._repr_svg_() is None          # Jupyter then shows repr()


def test_result_shows_its_summary_with_units_and_its_plots():
    r = springnet.load("sls").relaxation("-5 nm", "200 us", "20 us", points=50)
    page = r._repr_html_()
    assert f"initial_force = {human(r.summary['initial_force'], 'N')}" in page      # 75 nN, with its unit
    assert f"final_force   = {human(r.summary['final_force'], 'N')}" in page
    imgs = re.findall(r'<img alt="([^"]+)"[^>]*src="data:image/png;base64,([^"]+)"', page)
    assert [name for name, _ in imgs] == ["relaxation.png"]
    assert base64.b64decode(imgs[0][1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_tapping_result_energies_in_eV_too():
    r = springnet.load("sls").tapping(z_c="60 nm", cantilever={"Q": [100]}, steady={"window": 4})
    page = r._repr_html_()
    assert "E_ts" in page and " eV)" in page and page.count("<img") == 2       # force_distance and period
