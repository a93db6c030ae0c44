"""The term registry: one list of names, read by the scene parser, the model, both backends and the
reference; an unknown stretch name is an error naming the allowed ones everywhere, never a fallback."""
import numpy as np
import pytest

from morphsim.base.errors import SceneError
from morphsim.base.term_names import names_of_role, term_roles
from morphsim.sim import terms
from morphsim.sim.model import build_model
from test_reference import random_model


def test_file_names_are_the_imported_registry():
    """The scene layer reads the names from the files (no import); they are the imported modules'."""
    assert term_roles() == {n: t.ROLE for n, t in terms.REGISTRY.items()}
    assert names_of_role("stretch") == terms.STRETCH
    assert {"springs", "neo_hookean"} <= set(terms.STRETCH) and terms.BEND == ("hinge",)
    for name, t in terms.REGISTRY.items():
        assert t.NAME == name == t.__name__.rsplit(".", 1)[-1]


def test_every_stretch_term_has_kernels_in_both_frameworks():
    from kernels import taichi as kt
    from kernels.warp_backend import term_modules

    assert set(terms.STRETCH) == {n for n, m in term_modules().items() if m.ELEMENT == "triangle"}
    assert set(terms.STRETCH) == set(kt.names("triangle"))


def test_active_terms():
    model = random_model("neo_hookean")
    assert [t.NAME for t in terms.active(model)] == ["neo_hookean", "hinge"]


def test_unknown_stretch_is_an_error_everywhere():
    model = random_model("springs")
    model.stretch = "rubber"
    allowed = ", ".join(terms.STRETCH)
    with pytest.raises(ValueError, match=f"allowed {allowed}"):
        terms.active(model)
    from kernels.taichi_backend import TaichiBackend
    from kernels.warp_backend import WarpBackend

    for B in (WarpBackend, TaichiBackend):
        with pytest.raises(ValueError, match="stretch = 'rubber': allowed"):
            B(model)
    X, T = model.X, model.T
    with pytest.raises(ValueError, match=f"stretch = 'rubber': allowed {allowed}"):
        build_model(X, T, np.ones((len(T), 3)), thickness=0.05, stretch="rubber")


def test_unknown_stretch_in_a_scene():
    import morphsim

    # auto (chosen from the programmed contraction), then every stretch term the registry found
    with pytest.raises(SceneError, match="model.stretch = 'rubber': allowed: auto, " + ", ".join(terms.STRETCH)):
        morphsim.load_scene("scenes/cone.yaml").with_overrides({"model.stretch": "rubber"})
