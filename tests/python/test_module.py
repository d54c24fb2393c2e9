"""The module on its own: hits against a brute-force numpy reference, the arrays it returns, and
bad input, which raises with the tools' messages and writes nothing."""

import os
import threading

import numpy as np
import pytest

import kdt
from conftest import SAMPLES, scene_rays


def brute_force_closest(vertices, faces, o, d):
    """Nearest t of each ray over all triangles (Möller-Trumbore in float64, two-sided)."""
    tri = vertices[faces].astype(np.float64)
    v0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    best = np.full(len(o), np.inf)
    for i, (oi, di) in enumerate(zip(o.astype(np.float64), d.astype(np.float64))):
        p = np.cross(di, e2)
        det = np.einsum("ij,ij->i", e1, p)
        s = oi - v0
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.einsum("ij,ij->i", s, p) / det
            q = np.cross(s, e1)
            v = q @ di / det
            t = np.einsum("ij,ij->i", e2, q) / det
        ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & np.isfinite(t)
        if ok.any():
            best[i] = t[ok].min()
    return best


@pytest.fixture(scope="module")
def teapot():
    vertices, faces = kdt.load_mesh(os.path.join(SAMPLES, "teapot.ply"))
    return vertices, faces, kdt.build(vertices, faces)


def test_closest_hits_match_brute_force(teapot):
    vertices, faces, tree = teapot
    o, d = scene_rays(vertices, 300, seed=5)
    r = tree.trace(o, d, device="cpu")
    ref = brute_force_closest(vertices, faces, o, d)
    hit = np.isfinite(ref)
    # Rays that graze an edge may go either way in float; all others agree.
    agree = np.isfinite(r["t"]) == hit
    assert agree.mean() > 0.99 and hit.mean() > 0.3
    both = agree & hit
    np.testing.assert_allclose(r["t"][both], ref[both], rtol=1e-4)


def test_binned_top_levels_change_the_tree_not_the_robust_hits(teapot):
    vertices, faces, _ = teapot
    o, d = scene_rays(vertices, 2000, seed=11)
    exact = kdt.build(vertices, faces, binned_above=0, robust=True, reproducible=True)
    binned = kdt.build(vertices, faces, binned_above=64, robust=True, reproducible=True)
    assert exact.info()["nodes"] != binned.info()["nodes"]  # another tree...
    a = exact.trace(o, d, robust=True, device="cpu")
    b = binned.trace(o, d, robust=True, device="cpu")
    assert np.array_equal(a["hits"], b["hits"])  # ...with the robust mode's exact answers


def test_a_memory_limit_with_room_gives_the_same_tree(teapot, tmp_path):
    vertices, faces, _ = teapot
    free = kdt.build(vertices, faces, binned_above=256, reproducible=True)
    limited = kdt.build(vertices, faces, binned_above=256, memory_limit=16 * 2**30, reproducible=True)
    free.save(tmp_path / "free.kdt")
    limited.save(tmp_path / "limited.kdt")
    assert (tmp_path / "free.kdt").read_bytes() == (tmp_path / "limited.kdt").read_bytes()


def test_results_are_views_of_one_record_array(teapot):
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 100, seed=1)
    r = tree.trace(o, d, normals=False)
    assert "normal" not in r
    assert r["hits"].dtype.names == ("t", "prim", "u", "v") and r["hits"].itemsize == 16
    for k in ("t", "prim", "u", "v"):
        assert r[k].base is r["hits"] or np.shares_memory(r[k], r["hits"])
    assert r["prim"].dtype == np.uint32 and r["t"].dtype == np.float32


def test_scalar_and_per_ray_intervals(teapot):
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 500, seed=2)
    full = tree.trace(o, d)
    np.testing.assert_array_equal(tree.trace(o, d, tmin=np.zeros(500), tmax=np.full(500, np.inf))["t"], full["t"])
    # A ray whose interval ends before its hit misses; one that starts past it finds a later hit or none.
    hit = np.isfinite(full["t"])
    short = tree.trace(o, d, tmax=full["t"] * 0.999)
    assert np.isinf(short["t"][hit]).all()
    later = tree.trace(o, d, tmin=np.where(hit, full["t"] * 1.001, 0))
    assert (later["t"][hit] > full["t"][hit]).all()


def test_any_hit_agrees_with_closest_on_which_rays_hit(teapot):
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 1000, seed=4)
    np.testing.assert_array_equal(tree.trace(o, d, query="any")["prim"] != kdt.NO_HIT,
                                  tree.trace(o, d)["prim"] != kdt.NO_HIT)


def test_nan_rays_miss_as_spec_rays_says(teapot):
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 4, seed=6)
    o[0, 0] = np.nan
    d[1, 2] = np.nan
    r = tree.trace(o, d, tmin=np.array([0, 0, 5, 0], np.float32), tmax=np.array([1e9, 1e9, 1, 1e9], np.float32))
    assert (r["prim"][:3] == kdt.NO_HIT).all() and np.isinf(r["t"][:3]).all()


def test_threads_trace_at_once(teapot):
    """Two Python threads tracing the same tree get the same hits (the GIL is released)."""
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 20000, seed=8)
    ref = tree.trace(o, d)["t"]
    out = [None, None]
    threads = [threading.Thread(target=lambda i=i: out.__setitem__(i, tree.trace(o, d)["t"])) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for x in out:
        np.testing.assert_array_equal(x, ref)


def test_trace_all_counts_crossings(teapot):
    vertices, _, tree = teapot
    o, d = scene_rays(vertices, 300, seed=9)
    closest = tree.trace(o, d)
    r = tree.trace_all(o, d, keep=4)
    assert r["t"].shape == (300, 4)
    hit = closest["prim"] != kdt.NO_HIT
    np.testing.assert_array_equal(r["count"] > 0, hit)
    np.testing.assert_array_equal(r["t"][hit, 0], closest["t"][hit])  # nearest first


def unit_square():
    return np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32), np.array([[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("vertices, faces, error, message", [
    (np.zeros((4, 2), np.float32), [[0, 1, 2]], ValueError, r"vertices: expected shape \(N, 3\)"),
    (np.zeros((4, 3), np.int32), [[0, 1, 2]], TypeError, "vertices: expected a float array"),
    (None, np.zeros((2, 3), np.float32), TypeError, "faces: expected an integer array"),
    (None, [[0, 1]], ValueError, r"faces: expected shape \(M, 3\)"),
    (None, [[0, 1, 4]], kdt.InputError, "triangle 0 uses vertex index 4, but the mesh has only 4 vertices"),
    (None, [[0, 1, 2], [0, -1, 2]], kdt.InputError, "triangle 1 uses vertex index -1"),
    ("nan", None, kdt.InputError, "vertex 2 has a non-finite coordinate"),
    (None, np.zeros((0, 3), np.int64), kdt.InputError, "the mesh has no faces"),
])
def test_bad_meshes_raise(tmp_path, vertices, faces, error, message):
    v, f = unit_square()
    if isinstance(vertices, str):
        v[2, 1] = np.nan
    elif vertices is not None:
        v = vertices
    f = f if faces is None else np.asarray(faces)
    with pytest.raises(error, match=message):
        kdt.build(v, f).save(tmp_path / "t.kdt")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("options, error, message", [
    ({"traversal_cost": -1}, ValueError, "traversal"),
    ({"empty_bonus": 2}, ValueError, "empty"),
    ({"leaf_size": -1}, ValueError, "leaf_size: must be a whole number from 0"),
    ({"max_depth": 1000}, ValueError, "max_depth: must be a whole number from -1 to"),
    ({"binned_above": -1}, ValueError, "binned_above: must be a whole number from 0"),
    ({"memory_limit": -1}, ValueError, "memory_limit: must be a whole number from 0"),
    ({"memory_limit": 2**30, "binned_above": 0}, ValueError, "memory_limit: needs the binned top levels"),
    ({"memory_limit": 1000}, kdt.InputError, "memory limit of 0 MiB is too small"),
    ({"leaf_sise": 2}, TypeError, "unknown option 'leaf_sise'"),
])
def test_bad_options_raise(options, error, message):
    with pytest.raises(error, match=message):
        kdt.build(*unit_square(), **options)


def test_bad_files_raise_and_write_nothing(tmp_path, teapot):
    tree = teapot[2]
    (tmp_path / "bad.kdt").write_bytes(b"KDTREE01" + bytes(100))
    with pytest.raises(kdt.FormatError, match="bad.kdt"):
        kdt.open(tmp_path / "bad.kdt")
    with pytest.raises(kdt.FormatError, match="missing.kdt: cannot open the tree"):  # format/'s one error type
        kdt.open(tmp_path / "missing.kdt")
    os.mkdir(tmp_path / "dir")
    with pytest.raises(kdt.FileError, match="dir"):
        tree.save(tmp_path / "dir")
    with pytest.raises(kdt.InputError, match="missing.ply"):
        kdt.load_mesh(tmp_path / "missing.ply")
    assert sorted(os.listdir(tmp_path)) == ["bad.kdt", "dir"] and os.listdir(tmp_path / "dir") == []


@pytest.mark.parametrize("change, error, message", [
    (lambda o, d: (o[:, :2], d, {}), ValueError, r"origins: expected shape \(N, 3\)"),
    (lambda o, d: (o, d[:-1], {}), ValueError, "10 origins but 9 directions"),
    (lambda o, d: (o.astype(np.int32), d, {}), TypeError, "origins: expected a float array"),
    (lambda o, d: (o, d, {"tmin": np.zeros(3)}), ValueError, r"tmin: expected a number or shape \(10,\)"),
    (lambda o, d: (o, d, {"tmax": "far"}), TypeError, "tmax"),
    (lambda o, d: (o, d, {"query": "all"}), ValueError, "query: must be"),
    (lambda o, d: (o, d, {"device": "tpu"}), ValueError, "device: must be"),
    (lambda o, d: (o, d, {"robust": True}), ValueError, "robust tracing needs a tree built with kdbuild --robust"),
])
def test_bad_rays_raise(teapot, change, error, message):
    vertices, _, tree = teapot
    o, d, kwargs = change(*scene_rays(vertices, 10, seed=0))
    with pytest.raises(error, match=message):
        tree.trace(o, d, **kwargs)


@pytest.mark.skipif(kdt.HAVE_CUDA, reason="this build has CUDA")
def test_gpu_without_cuda_says_so(teapot):
    vertices, _, tree = teapot
    with pytest.raises(RuntimeError, match="built without CUDA"):
        tree.trace(*scene_rays(vertices, 1, seed=0), device="gpu")
