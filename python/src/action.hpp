#pragma once
// Commands from Python, checked the way Python expects: a wrong shape, dtype or a non-finite entry
// is a ValueError naming the problem (pybind11 turns py::value_error into it).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace bc {

// step() when no episode runs (before reset, or after T): Gymnasium's ResetNeeded.
struct ResetNeededError : std::logic_error {
  using std::logic_error::logic_error;
};

// Whether numpy would cast `dtype` to float64 safely and it holds numbers (not bool): ints, floats.
inline bool numeric_dtype(const pybind11::dtype& dtype) {
  const char k = dtype.kind();
  return (k == 'f' && dtype.itemsize() <= 8) || k == 'i' || k == 'u';
}

inline std::string shape_text(const pybind11::array& a) {
  std::string s = "(";
  for (pybind11::ssize_t i = 0; i < a.ndim(); ++i) s += std::to_string(a.shape(i)) + (a.ndim() == 1 ? "," : i + 1 < a.ndim() ? ", " : "");
  return s + ")";
}

// `values` (n entries, row after row) checked finite; `what` names them in the message.
inline void check_finite(const double* values, pybind11::ssize_t n, pybind11::ssize_t width, const char* what) {
  for (pybind11::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) {
      std::string where = width > 0 && n > width ? "[" + std::to_string(i / width) + ", " + std::to_string(i % width) + "]"
                                                 : "[" + std::to_string(i) + "]";
      throw pybind11::value_error(std::string(what) + where + " is " + (std::isnan(values[i]) ? "nan" : "inf") +
                                  " (expected finite numbers)");
    }
  }
}

// The array of `shape` (rows x 4, or (4,) with rows 0) from an action: an ndarray or a sequence of
// numbers, float64 or safely castable to it.
inline pybind11::array_t<double, pybind11::array::c_style> action_array(const pybind11::handle& action, pybind11::ssize_t rows,
                                                                        const char* what) {
  namespace py = pybind11;
  py::array a = py::isinstance<py::array>(action) ? py::reinterpret_borrow<py::array>(action) : py::array::ensure(action);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + ": " + py::str(py::type::of(action)).cast<std::string>() +
                          " is not an array of numbers");
  }
  if (!numeric_dtype(a.dtype()))
    throw py::value_error(std::string(what) + ": dtype " + py::str(a.dtype()).cast<std::string>() +
                          " (expected float32 or float64)");
  const bool ok = rows == 0 ? (a.ndim() == 1 && a.shape(0) == 4) : (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == 4);
  if (!ok)
    throw py::value_error(std::string(what) + ": shape " + shape_text(a) + " (expected " +
                          (rows == 0 ? std::string("(4,)") : "(" + std::to_string(rows) + ", 4)") + ")");
  auto d = py::array_t<double, py::array::c_style>::ensure(a);
  if (!d) throw py::error_already_set();
  check_finite(d.data(), d.size(), rows == 0 ? 0 : 4, what);
  return d;
}

inline Eigen::Vector4d action_from(const pybind11::handle& action) {
  const auto a = action_array(action, 0, "action");
  const double* p = a.data();
  return Eigen::Vector4d(p[0], p[1], p[2], p[3]);
}

}  // namespace bc
