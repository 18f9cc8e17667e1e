#pragma once
// Conversions and argument checks shared by the binding files. Every check raises ValueError
// (std::invalid_argument, translated by pybind11) that names the argument.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "snakecpp/math/types.hpp"
#include <utility>

namespace snakecpp::python {
namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An argument that takes anything array-like (a NumPy array, a list, a tuple), checked and converted by
/// to_vector / to_grounded / to_modes, which name it in their errors. It is its own type, not a py::handle, so that
/// signatures, help() and the generated stubs say numpy.typing.ArrayLike where they would say `object`.
struct __attribute__((visibility("hidden"))) ArrayLike {  // hidden, as pybind11's own types are
  py::handle obj;  // borrowed from the call's arguments: valid for the call
  operator py::handle() const { return obj; }
};

/// The largest magnitude an argument entry may have. No pose (m), angle (rad), rate or gain of a snake robot comes
/// near it; a larger finite value is a units or indexing bug upstream, and left through it turns into garbage poses
/// (phi = 1e308 gave a wheel heading of 1e308 and meaningless sines) instead of an error.
inline constexpr double kMaxArgumentMagnitude = 1e6;

/// Refuses a non-finite entry, or one beyond +-kMaxArgumentMagnitude, naming the argument and the index.
inline void check_entry(double v, const std::string& name, py::ssize_t i) {
  if (!std::isfinite(v)) throw std::invalid_argument(name + "[" + std::to_string(i) + "] is not finite");
  if (std::abs(v) > kMaxArgumentMagnitude) {
    static_assert(kMaxArgumentMagnitude == 1e6, "the message below spells the bound as 1e6");
    char text[96];
    std::snprintf(text, sizeof text, "[%zd] = %.6g is outside the allowed range [-1e6, 1e6]", static_cast<ssize_t>(i), v);
    throw std::invalid_argument(name + text);
  }
}

/// A 1-D float array of length `size` (any size if size < 0), finite and within +-kMaxArgumentMagnitude, as an
/// Eigen vector.
template <typename Vector>
Vector to_vector(const py::handle& obj, const char* name, int size) {
  // A complex array would be cast to its real part with only a NumPy warning: refused, not silently truncated.
  if (py::array raw = py::array::ensure(obj); raw && raw.dtype().kind() == 'c')
    throw std::invalid_argument(std::string(name) + " must be real numbers, got a complex array");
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
    check_entry(v(i), name, i);
  }
  return v;
}

/// Whether every entry of `a` is exactly 0 or 1 (False or True): what a mask may hold.
inline bool is_mask(const py::array& a) {
  if (a.dtype().kind() == 'b') return true;
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!d) return false;
  for (py::ssize_t i = 0; i < d.size(); ++i)
    if (!(d.data()[i] == 0.0 || d.data()[i] == 1.0)) return false;
  return true;
}

/// A bool array of length n (true = grounded) as a Grounded mask; 0/1 numbers are accepted, anything else refused.
inline Grounded to_grounded(const py::handle& obj, int n) {
  py::array raw = py::array::ensure(obj);
  if (!raw || raw.ndim() != 1 || raw.shape(0) != n)
    throw std::invalid_argument("grounded must be a bool array of shape (" + std::to_string(n) + ",)");
  if (!is_mask(raw)) throw std::invalid_argument("grounded must hold booleans or 0/1 (true = grounded)");
  auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(raw);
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
  py::array raw = py::array::ensure(obj);
  if (!raw || raw.ndim() != 2 || raw.shape(1) != n)
    throw std::invalid_argument("modes must be a bool array of shape (count, " + std::to_string(n) + ")");
  if (!is_mask(raw)) throw std::invalid_argument("modes must hold booleans or 0/1 (true = grounded)");
  auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(raw);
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

/// A Python value as TOML value text, for a dotted-key override ({"control.kv": 0.5} -> "0.5").
/// \throws std::invalid_argument naming the key for a value TOML cannot hold.
inline std::string toml_text(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return std::to_string(v.cast<long long>());
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (!std::isfinite(d)) throw std::invalid_argument("override " + key + ": the value must be finite");
    return py::repr(v).cast<std::string>();
  }
  if (py::isinstance<py::str>(v)) {
    std::string out = "\"";
    for (char c : v.cast<std::string>()) {
      if (c == '"' || c == '\\') out += '\\';
      if (static_cast<unsigned char>(c) < 0x20) throw std::invalid_argument("override " + key + ": control character");
      out += c;
    }
    return out + "\"";
  }
  if (py::isinstance<py::sequence>(v) || py::isinstance<py::array>(v)) {
    std::string out = "[";
    bool first = true;
    for (const py::handle item : py::iter(v)) {
      out += (first ? "" : ", ") + toml_text(item, key);
      first = false;
    }
    return out + "]";
  }
  throw std::invalid_argument("override " + key + ": a " + py::str(py::type::handle_of(v)).cast<std::string>() +
                              " is not a TOML value (need a bool, int, float, str or list)");
}

/// Overrides given as a dict {"section.key": value} or a list of "section.key=value" strings (the CLI's --set).
inline std::vector<std::pair<std::string, std::string>> to_overrides(const py::handle& obj) {
  std::vector<std::pair<std::string, std::string>> out;
  if (obj.is_none()) return out;
  if (py::isinstance<py::dict>(obj)) {
    for (const auto& [k, v] : obj.cast<py::dict>()) {
      const std::string key = py::str(k).cast<std::string>();
      out.emplace_back(key, toml_text(v, key));
    }
    return out;
  }
  for (const py::handle item : py::iter(obj)) {
    const std::string s = py::str(item).cast<std::string>();
    const auto eq = s.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("override \"" + s + "\" must be section.key=value (e.g. control.kv=0.5)");
    out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  return out;
}

}  // namespace snakecpp::python

namespace pybind11::detail {
/// Passes any object through as an ArrayLike (the checks come after, with the argument's name).
template <>
struct type_caster<snakecpp::python::ArrayLike> {
  PYBIND11_TYPE_CASTER(snakecpp::python::ArrayLike, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool) {
    if (!src) return false;
    value.obj = src;
    return true;
  }
  static handle cast(const snakecpp::python::ArrayLike& v, return_value_policy, handle) { return v.obj.inc_ref(); }
};
}  // namespace pybind11::detail
