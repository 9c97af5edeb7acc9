"""Every option of vtm::Options is a keyword with the C++ default."""

import inspect
import re

import vtm
from conftest import ROOT


def options_in_header():
    """The fields of struct Options in vtm.h: `type name = value;` lines."""
    text = (ROOT / "vtm.h").read_text()
    body = text[text.index("struct Options {"):]
    body = body[:body.index("\n};")]
    names = []
    for line in body.splitlines()[1:]:
        line = line.split("//")[0].strip()
        if not line.endswith(";") or line.startswith("enum"):
            continue
        names.append(re.findall(r"\w+", line.split("=")[0])[-1])
    return names


def test_every_option_is_a_keyword():
    header = options_in_header()
    assert "vertices" in header and "progress" in header
    assert list(vtm.default_options()) == header


def test_defaults_shown_in_the_signature():
    sig = inspect.signature(vtm.tetrahedralize)
    defaults = vtm.default_options()
    for name, value in defaults.items():
        assert sig.parameters[name].default == value
    assert defaults["vertices"] == 1000 and defaults["gradation"] == 1.0
    assert defaults["refinement"] == "automatic"
    for name in defaults:
        assert name in vtm.tetrahedralize.__doc__
    assert vtm.mesh_file.__doc__ and vtm.write.__doc__ and vtm.read.__doc__
