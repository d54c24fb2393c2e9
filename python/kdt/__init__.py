"""kdt: SAH kd-trees for triangle meshes, and ray tracing through them on the CPU or a GPU.

    import numpy as np, kdt
    vertices, faces = kdt.load_mesh("teapot.ply")        # or your own (N, 3) and (M, 3) arrays
    tree = kdt.build(vertices, faces)                    # kdbuild's algorithm and options
    tree.save("teapot.kdt")                              # the same file kdbuild writes
    hits = tree.trace(origins, directions)               # dict of numpy arrays
    hits["t"], hits["prim"], hits["u"], hits["v"], hits["normal"]

A miss has t = inf and prim = kdt.NO_HIT (0xFFFFFFFF). Errors raise kdt.InputError (the mesh),
kdt.FormatError (a .kdt file), kdt.FileError (I/O), ValueError or TypeError (arguments), with the
messages of the command-line tools. Tracing releases the GIL.
"""

import json as _json
import math as _math
import os as _os

import numpy as _np

from . import _kdt
from ._kdt import NO_HIT, HAVE_CUDA, Error, InputError, FormatError, FileError, GpuError  # noqa: F401
from ._kdt import GpuArray  # noqa: F401

__version__ = _kdt.__version__
__all__ = ["build", "open", "load_mesh", "Tree", "GpuArray", "NO_HIT", "HAVE_CUDA",
           "Error", "InputError", "FormatError", "FileError", "GpuError"]

_BUILD_DEFAULTS = dict(traversal_cost=1.0, intersection_cost=0.5, empty_bonus=0.2, leaf_size=1,
                       max_depth=-1, binned_above=_kdt.DEFAULT_BINNED_ABOVE, threads=0, memory_limit=0,
                       reproducible=False, robust=False)


def _in_gpu_memory(a):
    """Whether A is a CuPy or PyTorch (or other) array in CUDA memory (DLPack device types 2 and 13:
    CUDA, CUDA managed)."""
    if hasattr(a, "__cuda_array_interface__"):
        return True
    device = getattr(a, "__dlpack_device__", None)
    return device is not None and not isinstance(a, _np.ndarray) and device()[0] in (2, 13)


def _float_rows(a, name, columns=3):
    """A C-contiguous float32 (N, COLUMNS) array: A itself when it is one already (no copy)."""
    if _in_gpu_memory(a):
        raise TypeError(f"{name}: an array in GPU memory, where a numpy array is needed (trace() takes "
                        "GPU arrays, for origins and directions both; or copy: cupy.asnumpy(a), "
                        "tensor.cpu().numpy())")
    a = _np.asarray(a)
    if a.dtype.kind != "f":
        raise TypeError(f"{name}: expected a float array, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != columns:
        raise ValueError(f"{name}: expected shape (N, {columns}), got {a.shape}")
    return _np.ascontiguousarray(a, dtype=_np.float32)


def _interval_end(x, n, name):
    """tmin or tmax as a float32 (N,) or (1,) array (a scalar broadcasts)."""
    a = _np.asarray(x)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected a number or a float array, got dtype {a.dtype}")
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1 or a.shape[0] not in (1, n):
        raise ValueError(f"{name}: expected a number or shape ({n},), got {a.shape}")
    return _np.ascontiguousarray(a, dtype=_np.float32)


def _gpu_interface(a, name, shape_tail):
    """(address, row stride in floats, rows, gpu) of a float32 array in GPU memory, from its
    __cuda_array_interface__ (CuPy, PyTorch, Numba, kdt.GpuArray): read in place, never copied."""
    iface = getattr(a, "__cuda_array_interface__", None)
    if iface is None:
        raise TypeError(f"{name}: a GPU array without __cuda_array_interface__ (DLPack only); pass it "
                        "as a CuPy array (cupy.from_dlpack(a)) or a PyTorch tensor")
    if iface.get("typestr") != "<f4":
        raise TypeError(f"{name}: expected float32 in GPU memory, got typestr {iface.get('typestr')!r} "
                        "(convert on the GPU, e.g. a.astype(cupy.float32) or a.float())")
    if iface.get("mask") is not None:
        raise TypeError(f"{name}: masked GPU arrays are not accepted")
    shape = tuple(iface["shape"])
    if len(shape) != 1 + len(shape_tail) or tuple(shape[1:]) != shape_tail:
        want = "(N" + "".join(f", {c}" for c in shape_tail) + ")"
        raise ValueError(f"{name}: expected shape {want}, got {shape}")
    width = 1
    for c in shape_tail:
        width *= c
    strides = iface.get("strides")
    row = width
    if strides is not None and shape[0] > 0:
        inner_ok = all(s == 4 * w for s, w in zip(strides[1:], [1] * len(shape_tail)))
        if not inner_ok or strides[0] % 4 or strides[0] < 4 * width:
            raise ValueError(f"{name}: rows of a GPU array must be contiguous float32 (strides {strides})")
        row = strides[0] // 4
    address = int(iface["data"][0])
    gpu = _kdt.gpu_of_address(address) if shape[0] else 0
    if shape[0] and gpu < 0:
        raise TypeError(f"{name}: its __cuda_array_interface__ address is not in GPU memory")
    return address, row, shape[0], gpu


def _gpu_interval_end(x, n, name, gpu, keep):
    """tmin or tmax for rays in GPU memory: (address, step, value); a numpy array is copied to the
    rays' GPU (KEEP holds the copy for the call)."""
    if _in_gpu_memory(x):
        address, step, rows, where = _gpu_interface(x, name, ())
        if rows not in (1, n) or (rows and where != gpu):
            raise ValueError(f"{name}: expected a number or shape ({n},) on GPU {gpu}")
        return address, 0 if rows == 1 else step, 0.0
    a = _interval_end(x, n, name)
    if a.shape[0] == 1:
        return 0, 0, float(a[0])
    copy = GpuArray.from_numpy(a, gpu)
    keep.append(copy)
    return int(copy.__cuda_array_interface__["data"][0]), 1, 0.0


def _check_device(device):
    if device not in ("auto", "cpu", "gpu"):
        raise ValueError(f'device: must be "auto", "cpu" or "gpu", got {device!r}')


class Tree:
    """A kd-tree, built by kdt.build or opened by kdt.open. Tracing prepares the tree for a device
    once (on the first trace for that device) and reuses it afterwards."""

    def __init__(self, native):
        self._native = native
        self.last_trace_ms = None  # the tracer's own time in the last trace(), in ms (for benchmarks)

    @property
    def triangle_count(self):
        """Triangles in the tree (degenerate ones dropped)."""
        return self._native.triangle_count

    @property
    def mesh_face_count(self):
        """Triangles of the mesh it was built from; hits' prim values are below this."""
        return self._native.mesh_face_count

    @property
    def robust(self):
        """Whether the tree holds what robust=True tracing needs (built with robust=True)."""
        return self._native.robust

    def save(self, path):
        """Writes the tree as a .kdt file, atomically: on any error PATH is left as it was."""
        self._native.save(_os.fspath(path))

    def info(self):
        """Statistics of the tree: the dict `kdinfo --json` prints."""
        return _json.loads(self._native.info_json())

    def trace(self, origins, directions, tmin=0.0, tmax=_math.inf, query="closest", device="auto",
              robust=False, threads=0, normals=True):
        """Traces rays o + t d, t in [tmin, tmax], through the tree.

        origins, directions: float arrays of shape (N, 3) (float32 is used as it is; directions
        need not be normalised: t is in units of them). tmin, tmax: numbers or (N,) arrays.
        query: "closest" (nearest hit) or "any" (occlusion: some hit, stops at the first).
        device: "auto" (a GPU when one works, else the CPU), "cpu" or "gpu".
        robust: spec/ROBUST.md's exact answers (a tree built with robust=True).
        threads: CPU threads, 0 for all cores. normals: also return the hit normals.

        Returns a dict of numpy arrays: t (N,) float32 (inf for a miss), prim (N,) uint32 (the
        mesh triangle, NO_HIT for a miss), u, v (N,) float32 (barycentric weights of the
        triangle's second and third vertex), normal (N, 3) float32 (unit normal (v1-v0)x(v2-v0)
        of the triangle hit, zeros for a miss; absent with normals=False), and hits, the
        structured array of the records (t, prim, u, v) whose fields the others view.
        Rays with a NaN, an infinite origin or an empty interval are misses (spec/RAYS.md).

        Rays in GPU memory (origins and directions float32 arrays with __cuda_array_interface__:
        CuPy, PyTorch, Numba, kdt.GpuArray; tmin and tmax numbers, GPU or numpy arrays) are traced
        on their GPU without a copy through the host; t, prim, u, v and normal are then
        kdt.GpuArray (cupy.asarray(a), torch.as_tensor(a, device="cuda") view them; numpy()
        copies), equal bit for bit to the numpy path's, and there is no "hits" entry.
        """
        if _in_gpu_memory(origins) or _in_gpu_memory(directions):
            return self._trace_gpu(origins, directions, tmin, tmax, query, device, robust, normals)
        o, d, t0, t1 = self._rays(origins, directions, tmin, tmax, device)
        r = self._native.trace(o, d, t0, t1, query=query, device=device, robust=bool(robust),
                               threads=int(threads), normals=bool(normals))
        self.last_trace_ms = r["trace_ms"]
        hits = r["hits"]
        out = {"t": hits["t"], "prim": hits["prim"], "u": hits["u"], "v": hits["v"], "hits": hits}
        if normals:
            out["normal"] = r["normal"]
        return out

    def _trace_gpu(self, origins, directions, tmin, tmax, query, device, robust, normals):
        _check_device(device)
        if device == "cpu":
            raise ValueError('device="cpu" with rays in GPU memory: they are traced on their GPU '
                             '(device="auto" or "gpu"), or pass numpy arrays')
        o, o_row, n, gpu = _gpu_interface(origins, "origins", (3,))
        d, d_row, n_d, gpu_d = _gpu_interface(directions, "directions", (3,))
        if n != n_d:
            raise ValueError(f"origins and directions: {n} origins but {n_d} directions")
        if n and gpu != gpu_d:
            raise ValueError(f"origins and directions: on GPU {gpu} and GPU {gpu_d}")
        keep = []
        t0 = _gpu_interval_end(tmin, n, "tmin", gpu, keep)
        t1 = _gpu_interval_end(tmax, n, "tmax", gpu, keep)
        r = self._native.trace_gpu(o, o_row, d, d_row, n, t0[0], t0[1], t0[2], t1[0], t1[1], t1[2],
                                   query=query, robust=bool(robust), normals=bool(normals), gpu=gpu)
        self.last_trace_ms = r["trace_ms"]
        out = {k: r[k] for k in ("t", "prim", "u", "v")}
        if normals:
            out["normal"] = r["normal"]
        return out

    def trace_all(self, origins, directions, tmin=0.0, tmax=_math.inf, keep=8, device="auto",
                  robust=False, threads=0):
        """Every crossing of each ray (spec/ROBUST.md's all and count queries).

        Arguments as for trace; keep (0..64): how many of the nearest hits to return per ray.
        Returns a dict: count (N,) uint32 (crossings in [tmin, tmax]), flags (N,) uint32, and
        t, prim, u, v of shape (N, keep) (nearest first; misses past count), hits their records.
        """
        o, d, t0, t1 = self._rays(origins, directions, tmin, tmax, device)
        r = self._native.trace_all(o, d, t0, t1, keep=int(keep), device=device, robust=bool(robust),
                                   threads=int(threads))
        hits = r["hits"]
        return {"count": r["count"], "flags": r["flags"], "t": hits["t"], "prim": hits["prim"],
                "u": hits["u"], "v": hits["v"], "hits": hits}

    def _rays(self, origins, directions, tmin, tmax, device):
        _check_device(device)
        o = _float_rows(origins, "origins")
        d = _float_rows(directions, "directions")
        if o.shape[0] != d.shape[0]:
            raise ValueError(f"origins and directions: {o.shape[0]} origins but {d.shape[0]} directions")
        n = o.shape[0]
        return o, d, _interval_end(tmin, n, "tmin"), _interval_end(tmax, n, "tmax")

    def __repr__(self):
        return f"<kdt.Tree: {self.triangle_count} triangles>"


def build(vertices, faces, **options):
    """Builds the SAH kd-tree of a triangle mesh with kdbuild's algorithm.

    vertices: float array (N, 3) (float32 as it is; float64 is rounded to float32).
    faces: integer array (M, 3) of vertex indices; face i is the prim i of the hits.
    options (kdbuild's, same defaults): traversal_cost=1.0, intersection_cost=0.5,
    empty_bonus=0.2, leaf_size=1, max_depth=-1 (round(8 + 1.3 log2 M)), binned_above=16384
    (larger nodes choose their plane among bin boundaries; 0: the exact sweep everywhere),
    threads=0 (all cores), memory_limit=0 (bytes the process should stay within, as kdbuild
    --memory-limit: built in parts where one go would need more, the same tree; kdt.InputError
    when the mesh and its tree alone need more; 0: no limit),
    reproducible=False (store no build time, so that the bytes do not depend on the run),
    robust=False (also store what exact tracing needs). Also name: the mesh's name in messages.

    Raises kdt.InputError for a bad mesh (a non-finite coordinate, an index out of range, no
    triangle with an area), ValueError or TypeError for bad arguments.
    """
    name = options.pop("name", "<in-memory mesh>")
    unknown = sorted(set(options) - set(_BUILD_DEFAULTS))
    if unknown:
        raise TypeError(f"build: unknown option {unknown[0]!r}; the options are {', '.join(_BUILD_DEFAULTS)}")
    v = _float_rows(vertices, "vertices")
    f = _np.asarray(faces)
    if f.dtype.kind not in "iu":
        raise TypeError(f"faces: expected an integer array, got dtype {f.dtype}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces: expected shape (M, 3), got {f.shape}")
    if f.size and (f.min() < 0 or f.max() > 0xFFFFFFFF):
        bad = int(f.min()) if f.min() < 0 else int(f.max())
        row = int(_np.argwhere(f == bad)[0][0])
        raise InputError(f"{name}: triangle {row} uses vertex index {bad}, but the mesh has only {v.shape[0]} vertices")
    f = _np.ascontiguousarray(f, dtype=_np.uint32)
    merged = {**_BUILD_DEFAULTS, **options}
    return Tree(_kdt.build(v, f, name=str(name), **merged))


def open(path):  # noqa: A001 (the module's verb, as in kdt.open)
    """Opens a .kdt file: memory-mapped, every check of the reader run. Raises kdt.FormatError
    (naming the file, the section and the problem) or kdt.FileError."""
    return Tree(_kdt.open(_os.fspath(path)))


def load_mesh(path):
    """Reads an OBJ, PLY, OFF or STL mesh as kdbuild does: (vertices float32 (N, 3), faces
    uint32 (M, 3)), polygons split into fans in file order. Raises kdt.InputError."""
    return _kdt.load_mesh(_os.fspath(path))
