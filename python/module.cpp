// kdt._kdt: the C++ library (kdt/kdt.h) for Python. The package's __init__.py checks and converts
// the arrays and documents the functions; this layer takes them as they come out of it (float32
// and uint32, C-contiguous) and releases the GIL for the long work.
#include <pybind11/stl.h>

#include <climits>
#include <cstring>

#include "format/layout.h"
#include "python/py_tree.h"
#include "tracer/cuda/gpu_error.h"

namespace kdt::python {

namespace {

// A C-contiguous array of NDIM dimensions, the last of size LAST (0: any), of element T.
template <typename T>
std::span<const T> checked_span(const py::array_t<T, py::array::c_style>& a, const char* name, size_t last) {
  if (a.ndim() != 2 || size_t(a.shape(1)) != last)
    throw py::value_error(std::string(name) + ": expected an array of shape (N, " + std::to_string(last) + ")");
  return {a.data(), size_t(a.size())};
}

std::shared_ptr<PyTree> build(const py::array_t<float, py::array::c_style>& vertices,
                              const py::array_t<uint32_t, py::array::c_style>& faces, float traversal_cost,
                              float intersection_cost, float empty_bonus, long long leaf_size, long long max_depth,
                              long long binned_above, long long threads, long long memory_limit, bool reproducible,
                              bool robust, const std::string& name) {
  // The ranges kdbuild's options check (tools/kdbuild.cpp), in the same words.
  auto whole = [](const char* what, long long x, long long lo, long long hi) {
    if (x < lo || x > hi)
      throw py::value_error(std::string(what) + ": must be a whole number from " + std::to_string(lo) + " to " +
                            std::to_string(hi) + ", got " + std::to_string(x));
  };
  whole("leaf_size", leaf_size, 0, UINT32_MAX);
  whole("max_depth", max_depth, -1, format::kMaxTreeDepth);
  whole("binned_above", binned_above, 0, UINT32_MAX);
  whole("threads", threads, 0, INT_MAX);
  whole("memory_limit", memory_limit, 0, LLONG_MAX);
  if (memory_limit > 0 && binned_above == 0)
    throw py::value_error("memory_limit: needs the binned top levels, which binned_above=0 turns off");
  BuildOptions o;
  o.traversal_cost = traversal_cost;
  o.intersection_cost = intersection_cost;
  o.empty_bonus = empty_bonus;
  o.max_leaf_size = uint32_t(leaf_size);
  o.max_depth = int(max_depth);
  o.binned_above = uint32_t(binned_above);
  o.threads = int(threads);
  o.memory_limit = uint64_t(memory_limit);
  o.reproducible = reproducible;
  o.robust = robust;
  const auto v = checked_span(vertices, "vertices", 3);
  const auto f = checked_span(faces, "faces", 3);
  py::gil_scoped_release unlocked;
  return std::make_shared<PyTree>(Tree::build(v, f, o, name));
}

py::tuple load_mesh_arrays(const std::string& path) {
  Mesh mesh;
  {
    py::gil_scoped_release unlocked;
    mesh = load_mesh(path);
  }
  // Moved into capsules: the arrays are views of the vectors, no copy.
  auto array_of = [](auto&& data) {
    using V = std::decay_t<decltype(data)>;
    auto* owned = new V(std::move(data));
    py::capsule free(owned, [](void* p) { delete static_cast<V*>(p); });
    const py::ssize_t rows = py::ssize_t(owned->size() / 3);
    return py::array_t<typename V::value_type>({rows, py::ssize_t(3)}, owned->data(), free);
  };
  return py::make_tuple(array_of(std::move(mesh.vertices)), array_of(std::move(mesh.triangles)));
}

}  // namespace

PYBIND11_MODULE(_kdt, m) {
  m.doc() = "kdt's C++ library; use the kdt package, which checks the arguments";
  m.attr("__version__") = version();
  m.attr("NO_HIT") = kNoHit;
  m.attr("DEFAULT_BINNED_ABOVE") = kdt::builder::kDefaultBinnedAbove;
#if defined(KDT_HAVE_CUDA)
  m.attr("HAVE_CUDA") = true;
#else
  m.attr("HAVE_CUDA") = false;
#endif
  // The C++ errors, with their messages (the tools print the same after "TOOL: error: "). One
  // translator, so that the order is explicit: pybind11's own (ValueError...) go on to its
  // default translator, std::invalid_argument stays a ValueError, other runtime errors are kdt.Error.
  static py::handle error, input_error, format_error, file_error, gpu_error;
  error = py::exception<std::runtime_error>(m, "Error", PyExc_RuntimeError).release();
  input_error = py::exception<builder::InputError>(m, "InputError", PyExc_ValueError).release();
  format_error = py::exception<format::FormatError>(m, "FormatError", error.ptr()).release();
  file_error = py::exception<format::FileError>(m, "FileError", PyExc_OSError).release();
  gpu_error = py::exception<tracer::GpuError>(m, "GpuError", error.ptr()).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const builder::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const format::FormatError& e) {
      PyErr_SetString(format_error.ptr(), e.what());
    } catch (const format::FileError& e) {
      PyErr_SetString(file_error.ptr(), e.what());
    } catch (const tracer::GpuError& e) {
      PyErr_SetString(gpu_error.ptr(), e.what());
    } catch (const std::runtime_error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<PyTree, std::shared_ptr<PyTree>> tree(m, "Tree");
  tree.def("save", [](PyTree& t, const std::string& path) {
        py::gil_scoped_release unlocked;
        t.tree.save(path);
      }, py::arg("path"))
      .def("info_json", [](const PyTree& t) { return t.tree.info_json(); })
      .def_property_readonly("triangle_count", [](const PyTree& t) { return t.tree.triangle_count(); })
      .def_property_readonly("mesh_face_count", [](const PyTree& t) { return t.tree.mesh_face_count(); })
      .def_property_readonly("robust", [](const PyTree& t) { return t.tree.robust(); });
  bind_trace(tree);
  bind_gpu_arrays(m, tree);

  m.def("build", &build, py::arg("vertices"), py::arg("faces"), py::kw_only(), py::arg("traversal_cost"),
        py::arg("intersection_cost"), py::arg("empty_bonus"), py::arg("leaf_size"), py::arg("max_depth"),
        py::arg("binned_above"), py::arg("threads"), py::arg("memory_limit"), py::arg("reproducible"), py::arg("robust"),
        py::arg("name"));
  m.def("open", [](const std::string& path) {
        py::gil_scoped_release unlocked;
        return std::make_shared<PyTree>(Tree::open(path));
      }, py::arg("path"));
  m.def("load_mesh", &load_mesh_arrays, py::arg("path"));
}

}  // namespace kdt::python
