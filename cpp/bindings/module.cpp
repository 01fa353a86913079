// SPDX-License-Identifier: GPL-3.0-or-later
// mbtopo._core: declarations only. Each area binds itself in bind_<area>.cpp; exceptions are
// translated here, in one place, into the classes of mbtopo.errors.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "mbtopo/errors.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "mbtopo's private C++ core. Use the topic modules of mbtopo instead.";

  py::module_ errors = py::module_::import("mbtopo.errors");
  // Keep the Python classes alive for the life of the interpreter.
  static py::object py_error = errors.attr("MbtopoError");
  static py::object py_geometry = errors.attr("InvalidGeometryError");
  static py::object py_topology = errors.attr("TopologyError");
  static py::object py_medial = errors.attr("MedialAxisError");
  static py::object py_contract = errors.attr("InternalError");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mbtopo::GeometryError& e) {
      PyErr_SetString(py_geometry.ptr(), e.what());
    } catch (const mbtopo::TopologyError& e) {
      PyErr_SetString(py_topology.ptr(), e.what());
    } catch (const mbtopo::MedialAxisError& e) {
      PyErr_SetString(py_medial.ptr(), e.what());
    } catch (const mbtopo::ContractError& e) {
      PyErr_SetString(py_contract.ptr(), e.what());
    } catch (const mbtopo::Error& e) {
      PyErr_SetString(py_error.ptr(), e.what());
    }
  });

  mbtopo::bind_info(m);
  mbtopo::bind_medial(m);
  mbtopo::bind_process(m);
  mbtopo::bind_grid(m);
}
