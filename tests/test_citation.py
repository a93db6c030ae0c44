"""CITATION.cff: the fields CFF 1.2.0 requires, and the version the package says it is."""
import pathlib
import re

import yaml

import morphsim

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_citation_names_this_version_and_the_paper():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    version = re.search(r'(?m)^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(encoding="utf-8")).group(1)
    assert cff["cff-version"] == "1.2.0" and cff["message"] and cff["title"]
    assert cff["version"] == version == morphsim.__version__
    assert cff["license"] == "MIT" and cff["authors"] == [{"name": "morphsim developers"}]
    (paper,) = cff["references"]
    assert paper["type"] == "article" and paper["title"].startswith("Interfacial metric mechanics")
    assert [a["family-names"] for a in paper["authors"]] == ["Feng", "Duffy", "Warner", "Biggins"]
