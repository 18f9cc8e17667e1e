#pragma once
// Conversions and argument checks shared by the binding files. Every check raises ValueError
// (std::invalid_argument, translated by pybind11) that names the argument.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/types.hpp"

namespace snakecpp::python {
namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A 1-D float array of length `size` (any size if size < 0), finite, as an Eigen vector.
template <typename Vector>
Vector to_vector(const py::handle& obj, const char* name, int size) {
  Array a = Array::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(name) + " must be an array of numbers");
  if (a.ndim() != 1 || (size >= 0 && a.shape(0) != size))
    throw std::invalid_argument(std::string(name) + " must have shape (" + (size >= 0 ? std::to_string(size) : "n") +
                                ",), got ndim " + std::to_string(a.ndim()) +
                                (a.ndim() >= 1 ? " length " + std::to_string(a.shape(0)) : ""));
  if (a.shape(0) > Vector::MaxRowsAtCompileTime)
    throw std::invalid_argument(std::string(name) + " is longer than " +
                                std::to_string(Vector::MaxRowsAtCompileTime));
  Vector v(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    v(i) = a.at(i);
    if (!std::isfinite(v(i)))
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

/// A bool array of length n (true = grounded) as a Grounded mask.
inline Grounded to_grounded(const py::handle& obj, int n) {
  auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != n)
    throw std::invalid_argument("grounded must be a bool array of shape (" + std::to_string(n) + ",)");
  Grounded g;
  for (int i = 0; i < n; ++i) g.set(i, a.at(i));
  return g;
}

/// A Grounded mask as a bool array of length n.
inline py::array_t<bool> from_grounded(const Grounded& g, int n) {
  py::array_t<bool> out(n);
  for (int i = 0; i < n; ++i) out.mutable_at(i) = g.test(i);
  return out;
}

/// A bool array of shape (count, n) (true = grounded) as mode candidates; an empty set is an error.
inline std::vector<Grounded> to_modes(const py::handle& obj, int n) {
  auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != n)
    throw std::invalid_argument("modes must be a bool array of shape (count, " + std::to_string(n) + ")");
  if (a.shape(0) == 0) throw std::invalid_argument("modes: the candidate set is empty");
  std::vector<Grounded> out(a.shape(0));
  auto r = a.unchecked<2>();
  for (py::ssize_t c = 0; c < a.shape(0); ++c)
    for (int i = 0; i < n; ++i) out[c].set(i, r(c, i));
  return out;
}

/// Mode candidates as a bool array of shape (count, n), true = grounded.
inline py::array_t<bool> from_modes(const std::vector<Grounded>& modes, int n) {
  py::array_t<bool> out({static_cast<py::ssize_t>(modes.size()), static_cast<py::ssize_t>(n)});
  auto r = out.mutable_unchecked<2>();
  for (size_t c = 0; c < modes.size(); ++c)
    for (int i = 0; i < n; ++i) r(c, i) = modes[c].test(i);
  return out;
}

/// A controller evaluation (planar ControlInput or spatial::SpatialControlInput, which share these fields) as
/// the dict the Python surface returns.
template <typename Input>
py::dict input_dict(const Input& in) {
  py::dict d;
  d["u"] = Eigen::VectorXd(in.u);
  d["u_raw"] = Eigen::VectorXd(in.u_raw);
  d["stopped"] = in.stopped;
  d["status"] = std::string(to_string(in.status));
  d["error"] = Eigen::VectorXd(in.error);
  d["V_u"] = in.V_u;
  d["V_m"] = in.V_m;
  d["s_min_A"] = in.s_min_A;
  d["s_min_B"] = in.s_min_B;
  return d;
}

}  // namespace snakecpp::python
