"""The disk cache of derived tip scenes (springnet/cache.py, afm.scene.cached_scene, Scene.to_cache / from_cache): a scene from
the cache is the derived one (same generated source, phases, parameter layout and functions); entries
are keyed by the model's content, the scene's arguments and springnet's source; a damaged entry is
removed and rebuilt; only plain data is read back."""
import io
import pickle

import numpy as np
import pytest

import springnet
from springnet import cache
from springnet.afm.scene import Scene, cached_scene
from springnet.cachedir import damaged, usable_cache


@pytest.fixture()
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("SPRINGNET_CACHE", str(tmp_path))
    monkeypatch.delenv("SPRINGNET_DERIVED_CACHE", raising=False)
    return tmp_path / "derived"


def _same(a: Scene, b: Scene):
    assert a.source == b.source and a.key == b.key
    assert (a.n, a.prescribed, a.static, a.quadratures) == (b.n, b.prescribed, b.static, b.quadratures)
    assert [str(p) for p in a.P] == [str(p) for p in b.P] and a.i_omega2 == b.i_omega2
    assert (a.parameter_names, a.derived_source, a.literal) == (b.parameter_names, b.derived_source, b.literal)
    from springnet.afm.cantilever import Cantilever, Tip
    kw = {"amplitude": 60e-9, "frequency": 75e3} if a.prescribed else {}
    assert np.array_equal(a.parameters(Cantilever(), Tip(), 50e-9, **kw), b.parameters(Cantilever(), Tip(), 50e-9, **kw))
    assert list(a.phases) == list(b.phases)
    for name, pa in a.phases.items():
        pb = b.phases[name]
        assert sorted(vars(pa)) == sorted(vars(pb))
        for f, va in vars(pa).items():
            if f != "fns":
                vb = getattr(pb, f)
                assert (np.array_equal(va, vb) if isinstance(va, np.ndarray) else va == vb), (name, f)
        rng = np.random.default_rng(1)
        Y, P, ZG = rng.random(pa.size(a.n)), rng.random(len(a.P)), np.zeros(4)
        for fn, size in (("rhs", Y.size), ("obs", 8), ("pos", len(pa.node_names))):
            oa, ob = np.zeros(size), np.zeros(size)
            pa.fns[fn](0.3, Y, P, ZG, oa)
            pb.fns[fn](0.3, Y, P, ZG, ob)
            assert np.array_equal(oa, ob), (name, fn)
        assert pa.fns["event"](0.3, Y, P, ZG) == pb.fns["event"](0.3, Y, P, ZG)


@pytest.mark.parametrize("preset, n_modes, prescribed", [("sls", 3, False), ("sls", 1, True), ("snls", 1, False),
                                                         ("dmt_garcia", 2, False)])
def test_a_cached_scene_is_the_derived_one(cache_dir, preset, n_modes, prescribed):
    fresh = Scene(springnet.load(preset), n_modes, prescribed=prescribed)
    first = cached_scene(springnet.load(preset), n_modes, prescribed=prescribed)     # derived, stored
    assert "_symbolic" not in vars(first) and len(list(cache_dir.glob("scene_*.pkl"))) == 1
    again = cached_scene(springnet.load(preset), n_modes, prescribed=prescribed)     # from the disk
    assert "_symbolic" in vars(again) and "_exprs" not in vars(again)
    _same(fresh, again)
    # the symbolic attributes (only the derivation reads them) are derived again on first use
    assert str(again.z_tip) == str(fresh.z_tip) and "_symbolic" not in vars(again)
    assert all(p.is_Symbol for p in again.P)


def test_the_key_is_the_models_content_and_the_scenes_arguments(cache_dir):
    m = springnet.load("sls")
    keys = {cache.key("scene", m.spec, n_modes=n, prescribed=p, bimodal=b)
            for n, p, b in ((1, False, False), (3, False, False), (3, True, False), (3, False, True))}
    assert len(keys) == 4
    other = springnet.load("sls", set={"k_e": "8 N/m"})
    assert cache.key("scene", other.spec, n_modes=1, prescribed=False, bimodal=False) not in keys
    assert cache.key("scene", springnet.load("sls").spec, n_modes=1, prescribed=False, bimodal=False) in keys
    cached_scene(other, 1)
    s = cached_scene(springnet.load("sls", set={"k_e": "8 N/m"}), 1)
    assert "_symbolic" in vars(s)
    _same(s, Scene(springnet.load("sls", set={"k_e": "8 N/m"}), 1))


def test_a_damaged_entry_is_removed_and_rebuilt(cache_dir):
    cached_scene(springnet.load("sls"), 1)
    (entry,) = cache_dir.glob("scene_*.pkl")
    for damage in (b"", entry.read_bytes()[:100], b"not a pickle at all",
                   pickle.dumps({"format": cache.FORMAT, "kind": "scene", "key": "another", "payload": {}})):
        entry.write_bytes(damage)
        s = cached_scene(springnet.load("sls"), 1)
        assert "_symbolic" not in vars(s)                     # derived again ...
        assert entry.exists() and entry.read_bytes() != damage  # ... and stored again
        _same(s, cached_scene(springnet.load("sls"), 1))
    # a well-formed entry that no longer fits the code (a missing attribute) is rebuilt as well
    k = entry.stem.split("_", 1)[1]
    cache.store("scene", k, {"attrs": {"phases": {}}, "dropped": []}, usable_cache(), damaged)
    s = cached_scene(springnet.load("sls"), 1)
    assert "_symbolic" not in vars(s) and s.source


def test_an_entry_of_an_earlier_format_is_not_read(cache_dir):
    """Format 1's scenes had a shorter P (no model parameters): such an entry is removed and rebuilt."""
    cached_scene(springnet.load("snls"), 1)
    (entry,) = cache_dir.glob("scene_*.pkl")
    old = pickle.loads(entry.read_bytes())
    old["format"] = 1
    entry.write_bytes(pickle.dumps(old))
    s = cached_scene(springnet.load("snls"), 1)
    assert "_symbolic" not in vars(s) and pickle.loads(entry.read_bytes())["format"] == cache.FORMAT == 2


class NotPlain:
    pass


def test_only_plain_data_is_read_back(cache_dir):
    assert not cache.is_plain(NotPlain()) and not cache.store("scene", "x" * 32, {"a": NotPlain()}, usable_cache(), damaged)
    assert cache.is_plain({"a": [1, 2.5, "s", None, (True,)], "b": np.zeros((2, 3)), 3: np.float64(1)})
    raw = pickle.dumps({"format": cache.FORMAT, "kind": "scene", "key": "k", "payload": NotPlain()})
    with pytest.raises(pickle.UnpicklingError):
        cache._PlainUnpickler(io.BytesIO(raw)).load()
    path = cache_dir / "scene_k.pkl"
    path.parent.mkdir(parents=True)
    path.write_bytes(raw)
    assert cache.load("scene", "k", usable_cache(), damaged) is None and not path.exists()


def test_the_cache_can_be_turned_off(cache_dir, monkeypatch):
    monkeypatch.setenv("SPRINGNET_DERIVED_CACHE", "0")
    cached_scene(springnet.load("sls"), 1)
    s = cached_scene(springnet.load("sls"), 1)
    assert "_symbolic" not in vars(s) and not cache_dir.exists()


def test_an_entry_is_never_trusted_across_a_code_change(cache_dir, monkeypatch):
    spec = springnet.load("sls").spec
    before = cache.key("scene", spec, n_modes=1, prescribed=False, bimodal=False)
    assert len(cache.source_hash()) == 64
    monkeypatch.setattr(cache, "_SOURCE_HASH", ["springnet's source as edited"])
    assert cache.key("scene", spec, n_modes=1, prescribed=False, bimodal=False) != before
