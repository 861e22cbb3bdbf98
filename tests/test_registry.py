"""The generic registry: names, entry points (lazy, broken plugins), errors."""

from importlib import metadata

import numpy as np
import pytest

from infomotiv import estimators
from infomotiv import registry as registry_mod
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.registry import PluginLoadError, Registry, UnknownNameError


class Thing:
    def __init__(self, size=1):
        self.size = size


@pytest.fixture
def fake_entry_points(monkeypatch):
    """Make metadata.entry_points return our own entries for group 'test.things'."""
    eps = [
        metadata.EntryPoint("good", "tests.test_registry:Thing", "test.things"),
        metadata.EntryPoint("broken", "tests.no_such_module:Thing", "test.things"),
        metadata.EntryPoint("badattr", "tests.test_registry:NoSuchThing", "test.things"),
    ]
    real = metadata.entry_points

    def entry_points(**kw):
        if kw.get("group") == "test.things":
            return metadata.EntryPoints(eps)
        return real(**kw)

    monkeypatch.setattr(registry_mod.metadata, "entry_points", entry_points)
    return eps


def test_entry_points_are_listed_without_loading(fake_entry_points, monkeypatch):
    reg = Registry("thing", "test.things")
    assert reg.available() == ["badattr", "broken", "good"]
    obj = reg.get("good", size=3)
    assert isinstance(obj, Thing) and obj.size == 3


def test_broken_plugin_names_itself_and_spares_the_others(fake_entry_points):
    reg = Registry("thing", "test.things")
    with pytest.raises(PluginLoadError, match="thing plugin 'broken'.*no_such_module"):
        reg.get("broken")
    with pytest.raises(PluginLoadError, match="'badattr'"):
        reg.get("badattr")
    assert reg.get("good").size == 1  # unaffected


def test_unknown_name_lists_available_and_suggests():
    reg = Registry("thing", "test.nothing")
    reg.register("alpha", Thing)
    reg.register("beta", Thing)
    with pytest.raises(UnknownNameError, match=r"unknown thing 'alpah'.*'alpha'.*alpha, beta"):
        reg.get("alpah")
    # usable as both KeyError and ValueError, with a readable message
    with pytest.raises(KeyError):
        reg.get("gamma")
    with pytest.raises(ValueError):
        reg.get("gamma")


def test_register_defaults_override_and_factories():
    reg = Registry("thing", "test.nothing", base=Thing)
    reg.register("big", Thing, size=10)
    assert reg.get("big").size == 10 and reg.get("big", size=2).size == 2
    with pytest.raises(ValueError, match="already registered"):
        reg.register("big", Thing)
    reg.register("big", lambda size=5: Thing(size), override=True)
    assert reg.get("big").size == 5
    reg.register("lazy", "tests.test_registry:Thing")
    assert isinstance(reg.get("lazy"), Thing)
    with pytest.raises(ValueError, match="module:attr"):
        reg.register("bad", "no-colon")
    with pytest.raises(TypeError, match="callable"):
        reg.register("bad", 42)
    # classes and instances pass through
    assert reg.get(Thing, size=4).size == 4
    t = Thing()
    assert reg.get(t) is t
    with pytest.raises(TypeError, match="instance"):
        reg.get(t, size=3)
    with pytest.raises(TypeError, match="registered name"):
        reg.get(3.5)
    reg.unregister("big")
    assert "big" not in reg


def test_builtin_estimators_come_through_the_entry_point_group():
    names = {ep.name for ep in metadata.entry_points(group="infomotiv.estimators")}
    assert "binned" in names
    assert estimators.registry.spec("binned").entry_point == (
        "infomotiv.estimators.binned:BinnedEstimator"
    )
    assert estimators.available() == sorted(estimators.available())
    assert "binned" in estimators.available()


def test_estimators_register_a_third_party_estimator():
    class Constant(BinnedEstimator):
        name = "constant-test"

        def _entropy(self, X):
            return 0.0

    estimators.register("constant-test", Constant)
    try:
        assert "constant-test" in estimators.available()
        assert estimators.get("constant-test", bins=3).entropy(np.arange(5.0)) == 0.0
    finally:
        estimators.registry.unregister("constant-test")
    assert "constant-test" not in estimators.available()


def test_get_passes_instances_and_classes():
    est = BinnedEstimator(bins=4)
    assert estimators.get(est) is est
    assert estimators.get(BinnedEstimator, bins=5).bins == 5
    with pytest.raises(UnknownNameError, match="Available: .*binned"):
        estimators.get("nope")


def test_a_third_party_distribution_plugs_in_through_entry_points(tmp_path, monkeypatch):
    """A real (if tiny) installed distribution: dist-info with entry_points.txt on sys.path."""
    import sys

    from infomotiv import learners, tasks

    (tmp_path / "thirdparty_plugin.py").write_text(
        "from infomotiv.estimators.binned import BinnedEstimator\n"
        "from infomotiv.learners.random_search import RandomSampling\n"
        "class Coarse(BinnedEstimator):\n"
        "    def __init__(self, base=2):\n"
        "        super().__init__(bins=2, base=base)\n"
    )
    dist = tmp_path / "thirdparty_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: thirdparty-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[infomotiv.estimators]\ncoarse = thirdparty_plugin:Coarse\n"
        "broken = thirdparty_plugin:NoSuchThing\n"
        "[infomotiv.learners]\nmy-sampler = thirdparty_plugin:RandomSampling\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    for reg in (estimators.registry, learners.registry, tasks.registry):
        reg.refresh()
    try:
        assert {"coarse", "broken", "binned"} <= set(estimators.available())
        est = estimators.get("coarse")
        x = np.r_[np.zeros(5), np.ones(5)]
        assert est.entropy(x) == pytest.approx(1.0, abs=1e-12)
        assert estimators.registry.spec("coarse").distribution == "thirdparty-plugin"
        with pytest.raises(PluginLoadError, match="'broken'.*thirdparty-plugin"):
            estimators.get("broken")
        assert estimators.get("binned", bins=2).entropy(x) == pytest.approx(1.0)  # unaffected
        opt = learners.get("my-sampler", n_params=3, seed=0)
        assert opt.ask().shape[1] == 3
    finally:
        sys.modules.pop("thirdparty_plugin", None)
        monkeypatch.undo()
        for reg in (estimators.registry, learners.registry, tasks.registry):
            reg.refresh()
    assert "coarse" not in estimators.available()


@pytest.mark.parametrize(
    "module, name, params, bad, valid",
    [
        ("learners", "pgpe", {"sigma": 1.0}, "'sigma'", "sigma_init"),
        ("tasks", "cartpole-swingup", {"controler": "B"}, "'controler'", "controller"),
        ("combiners", "linear", {"gama": 0.1}, "'gama'", "gamma"),
        ("estimators", "binned", {"bin": 3}, "'bin'", "bins"),
        ("estimators", "ksg", {"standardize": True}, "'standardize'", "standardise"),
        # pairwise takes **params and passes them on: the inner estimator refuses them
        ("estimators", "pairwise", {"bin": 3}, "'bin'", "bins"),
    ],
)
def test_unknown_keyword_lists_the_valid_ones(module, name, params, bad, valid):
    import importlib
    import inspect

    mod = importlib.import_module(f"infomotiv.{module}")
    with pytest.raises(TypeError) as info:
        mod.get(name, **params)
    msg = str(info.value)
    assert "\n" not in msg and bad in msg and f"did you mean {valid!r}" in msg
    # every listed name is a real parameter of the factory, and all of them are listed
    factory = mod.registry.factory(name if name != "pairwise" else "binned")
    real = [p for p in inspect.signature(factory).parameters if p not in ("self",)]
    listed = msg.split("valid are: ")[1].split(", ")
    assert listed == [p for p in real if p != "kwargs" and p != "params"]


def test_unknown_keyword_of_a_class_and_of_kwargs_factories():
    reg = Registry("thing", "test.nothing")
    reg.register("t", Thing)
    with pytest.raises(TypeError, match=r"thing 't' got unexpected parameter 'sise'.*size"):
        reg.get("t", sise=2)
    with pytest.raises(TypeError, match=r"thing 'Thing' got unexpected parameter"):
        reg.get(Thing, colour=1)

    def free(**kw):
        return kw

    reg.register("free", free)
    assert reg.get("free", anything=1) == {"anything": 1}  # **kwargs: left to the factory


def test_did_you_mean_ignores_case():
    with pytest.raises(UnknownNameError, match="Did you mean 'ksg'"):
        estimators.get("KSG")
