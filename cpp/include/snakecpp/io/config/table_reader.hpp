#pragma once
/// \file io/config/table_reader.hpp
/// Typed, range-checked reading of one TOML table, for every section of the snakecpp config.
///
/// Tutorial
/// --------
///     TableReader r(doc, "robot");                       // the [robot] table (may be absent: all defaults)
///     int n = r.integer("n", 9, 4, kMaxWheels);           // default 9, allowed 4..32
///     double l = r.number("link_length", 0.0685, Range::open_closed(0, 10));
///     r.finish();                                         // any key not read above is an error
///
/// Every error is a ConfigError whose message names the section, the key and the allowed range, e.g.
/// `config: [robot] n = 2 is out of range: need 4 <= n <= 32`. ConfigError derives from std::invalid_argument,
/// which pybind11 raises in Python as ValueError.
///
/// The schema is the readers themselves: given a `Schema` sink, every getter also records what it read (section,
/// key, type, default, allowed values, meaning). `config::schema()` runs every section's reader on an empty
/// document that way, so the documented keys, defaults and ranges are the ones the parser applies, by
/// construction (docs/configuration.md is generated from it).
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace snakecpp::config {

/// A configuration error that names the offending key.
struct ConfigError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// One key of the schema, as recorded by a TableReader in describe mode.
struct KeyInfo {
  std::string section;   ///< the table, e.g. "control"
  std::string key;       ///< the key, e.g. "kv"
  std::string type;      ///< "number", "integer", "bool", "string", "numbers[6]", "rows[6]", "strings"
  std::string fallback;  ///< the default, as text ("" = none: required or absent)
  std::string allowed;   ///< the allowed values, as text
  std::string doc;       ///< what it means, with its unit
  std::string models;    ///< "planar", "spatial" or "" (both)
};

/// Where a describe-mode reader records its keys.
using Schema = std::vector<KeyInfo>;

/// What a section's reader needs to know of the core sections (parsed first).
struct Context {
  int n = 9;               ///< [robot] n
  double link_length = 0.0685;  ///< [robot] link_length [m]
  double dt = 0.05;        ///< [control] dt [s]
  bool spatial = false;    ///< the config has a [spatial] section (the 3D model)
};

/// An allowed interval for a number; each end open or closed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();  ///< lower end
  double hi = std::numeric_limits<double>::infinity();   ///< upper end
  bool lo_open = false;                                  ///< lower end excluded
  bool hi_open = false;                                  ///< upper end excluded

  /// lo <= x <= hi
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// lo < x <= hi
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  /// lo < x (finite)
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  /// 0 <= x (finite)
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  /// any finite x
  static Range any() { return {}; }

  /// Whether x lies in the range (NaN and inf never do).
  bool contains(double x) const {
    if (!std::isfinite(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    if (hi_open ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
  /// "0 < x <= 10" with the variable named.
  std::string describe(const std::string& name) const {
    std::ostringstream s;
    s.precision(10);
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo) s << lo << (lo_open ? " < " : " <= ");
    s << name;
    if (has_hi) s << (hi_open ? " < " : " <= ") << hi;
    if (!has_lo && !has_hi) s << " finite";
    return s.str();
  }
};

/// Reads the keys of one table and remembers which were read, so that `finish()` can reject the rest.
class TableReader {
 public:
  /// Reader of table `section` of `doc`; an absent table reads as empty (every key takes its default). With
  /// `schema`, every key read is also recorded there (once), tagged with `models`.
  TableReader(const toml::table& doc, std::string section, Schema* schema = nullptr, std::string models = "")
      : section_(std::move(section)), schema_(schema), models_(std::move(models)) {
    if (const toml::node* node = doc.get(section_)) {
      table_ = node->as_table();
      if (!table_) fail("[" + section_ + "] must be a table");
    }
  }

  /// The section name, as written in the file.
  const std::string& section() const { return section_; }
  /// Whether the table (or key) is present.
  bool present() const { return table_ != nullptr; }
  /// Whether `key` is present.
  bool has(const std::string& key) const { return table_ && table_->get(key); }

  /// A number (integer or float in the file) in `range`; `fallback` if absent.
  double number(const std::string& key, double fallback, const Range& range, const char* doc = "",
                const std::string& fallback_text = "") {
    note(key, "number", fallback_text.empty() ? fmt(fallback) : fallback_text, range.describe(key), doc);
    const toml::node* node = get(key);
    if (!node) return fallback;
    double v = 0;
    if (auto f = node->value<double>()) v = *f;
    else fail(where(key) + " must be a number");
    if (!range.contains(v)) fail(where(key) + " = " + fmt(v) + " is out of range: need " + range.describe(key));
    return v;
  }

  /// An integer in [lo, hi]; `fallback` if absent.
  int integer(const std::string& key, int fallback, int lo, int hi, const char* doc = "",
              const std::string& fallback_text = "", const std::string& allowed_text = "") {
    note(key, "integer", fallback_text.empty() ? std::to_string(fallback) : fallback_text,
         allowed_text.empty() ? std::to_string(lo) + " <= " + key + " <= " + std::to_string(hi) : allowed_text, doc);
    const toml::node* node = get(key);
    if (!node) return fallback;
    if (!node->is_integer()) fail(where(key) + " must be an integer");
    const auto v = node->as_integer()->get();
    if (v < lo || v > hi)
      fail(where(key) + " = " + std::to_string(v) + " is out of range: need " + std::to_string(lo) + " <= " + key +
           " <= " + std::to_string(hi));
    return static_cast<int>(v);
  }

  /// A boolean; `fallback` if absent.
  bool boolean(const std::string& key, bool fallback, const char* doc = "") {
    note(key, "bool", fallback ? "true" : "false", "true, false", doc);
    const toml::node* node = get(key);
    if (!node) return fallback;
    if (!node->is_boolean()) fail(where(key) + " must be true or false");
    return node->as_boolean()->get();
  }

  /// A string from `allowed` (any string if `allowed` is empty); `fallback` if absent.
  std::string string(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed = {},
                     const char* doc = "") {
    if (schema_) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      note(key, "string", "\"" + fallback + "\"", list.empty() ? "any string" : list, doc);
    }
    const toml::node* node = get(key);
    if (!node) return fallback;
    if (!node->is_string()) fail(where(key) + " must be a string");
    std::string v = node->as_string()->get();
    if (!allowed.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& a : allowed) {
        ok = ok || a == v;
        list += (list.empty() ? "\"" : ", \"") + a + "\"";
      }
      if (!ok) fail(where(key) + " = \"" + v + "\" is not allowed: need one of " + list);
    }
    return v;
  }

  /// An array of numbers, each in `range`, of length `size` (any length if size < 0); `fallback` if absent.
  /// With `allow_scalar`, a single number is accepted and repeated `size` times (e.g. Kp = 4 for 4 I_6).
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, int size, const Range& range,
                              bool allow_scalar = false, const char* doc = "", const std::string& fallback_text = "",
                              const std::string& size_text = "") {
    if (schema_) {
      std::string d = fallback_text;
      if (d.empty()) {
        for (std::size_t i = 0; i < fallback.size(); ++i) d += (i ? ", " : "[") + fmt(fallback[i]);
        d += fallback.empty() ? "" : "]";
      }
      const std::string count = !size_text.empty() ? size_text : size >= 0 ? std::to_string(size) : "";
      note(key, "numbers[" + count + "]" + (allow_scalar ? " or number" : ""), d, "each " + range.describe(key), doc);
    }
    const toml::node* node = get(key);
    if (!node) return fallback;
    std::vector<double> out;
    if (auto f = node->value<double>(); f && allow_scalar && size > 0) {
      out.assign(size, *f);
    } else if (const toml::array* a = node->as_array()) {
      for (size_t i = 0; i < a->size(); ++i) {
        auto f = a->get(i)->value<double>();
        if (!f) fail(where(key) + "[" + std::to_string(i) + "] must be a number");
        out.push_back(*f);
      }
    } else {
      fail(where(key) + " must be an array of numbers" + (allow_scalar ? " or a number" : ""));
    }
    if (size >= 0 && static_cast<int>(out.size()) != size)
      fail(where(key) + " must have " + std::to_string(size) + " values, got " + std::to_string(out.size()));
    for (size_t i = 0; i < out.size(); ++i)
      if (!range.contains(out[i]))
        fail(where(key) + "[" + std::to_string(i) + "] = " + fmt(out[i]) + " is out of range: need " +
             range.describe(key));
    return out;
  }

  /// An array of arrays of numbers (rows of length `cols`); `fallback` if absent.
  std::vector<std::vector<double>> rows(const std::string& key, const std::vector<std::vector<double>>& fallback,
                                        int cols, const Range& range, const char* doc = "") {
    note(key, "rows[" + std::to_string(cols) + "]", "", "each " + range.describe(key), doc);
    const toml::node* node = get(key);
    if (!node) return fallback;
    const toml::array* a = node->as_array();
    if (!a) fail(where(key) + " must be an array of arrays");
    std::vector<std::vector<double>> out;
    for (size_t r = 0; r < a->size(); ++r) {
      const toml::array* row = a->get(r)->as_array();
      if (!row) fail(where(key) + "[" + std::to_string(r) + "] must be an array of numbers");
      std::vector<double> v;
      for (size_t c = 0; c < row->size(); ++c) {
        auto f = row->get(c)->value<double>();
        if (!f) fail(where(key) + "[" + std::to_string(r) + "][" + std::to_string(c) + "] must be a number");
        if (!range.contains(*f))
          fail(where(key) + "[" + std::to_string(r) + "][" + std::to_string(c) + "] = " + fmt(*f) +
               " is out of range: need " + range.describe(key));
        v.push_back(*f);
      }
      if (static_cast<int>(v.size()) != cols)
        fail(where(key) + "[" + std::to_string(r) + "] must have " + std::to_string(cols) + " values, got " +
             std::to_string(v.size()));
      out.push_back(std::move(v));
    }
    return out;
  }

  /// An array of strings, each from `allowed` (any string if `allowed` is empty); `fallback` if absent.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback,
                                   const std::vector<std::string>& allowed = {}, const char* doc = "") {
    note(key, "strings", fallback.empty() ? "[]" : "", allowed.empty() ? "any strings" : "see the meaning", doc);
    const toml::node* node = get(key);
    if (!node) return fallback;
    const toml::array* a = node->as_array();
    if (!a) fail(where(key) + " must be an array of strings");
    std::vector<std::string> out;
    for (size_t i = 0; i < a->size(); ++i) {
      auto v = a->get(i)->value<std::string>();
      if (!v) fail(where(key) + "[" + std::to_string(i) + "] must be a string");
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
        fail(where(key) + "[" + std::to_string(i) + "] = \"" + *v + "\" is not allowed");
      out.push_back(*v);
    }
    return out;
  }

  /// While alive, the reader records nothing in its schema: for keys that are accepted but not documented (the
  /// statistics a calibration writes next to its results).
  class Silence {
   public:
    explicit Silence(TableReader& r) : r_(r), saved_(r.schema_) { r.schema_ = nullptr; }
    ~Silence() { r_.schema_ = saved_; }
    Silence(const Silence&) = delete;
    Silence& operator=(const Silence&) = delete;

   private:
    TableReader& r_;
    Schema* saved_;
  };

  /// Declares that `key` of this section was renamed or moved: finish() refuses it, naming `now` (e.g.
  /// "[modes] min_support_margin"), instead of calling it unknown.
  void moved(const std::string& key, const std::string& now) { moved_.emplace_back(key, now); }

  /// Rejects every key that no getter asked for, naming the key and listing the allowed ones.
  void finish() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string key(k.str());
      for (const auto& [old, now] : moved_)
        if (old == key) fail(where(key) + " is no longer read here: use " + now);
      if (!read_.count(key)) {
        std::string list;
        for (const auto& r : read_) list += (list.empty() ? "" : ", ") + r;
        fail("unknown key [" + section_ + "] " + key + (list.empty() ? "" : "; allowed keys: " + list));
      }
    }
  }

  /// Throws a ConfigError with the message prefixed by "config: ".
  [[noreturn]] static void fail(const std::string& message) { throw ConfigError("config: " + message); }

  /// "[section] key", for messages.
  std::string where(const std::string& key) const { return "[" + section_ + "] " + key; }

 private:
  const toml::node* get(const std::string& key) {
    read_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  void note(const std::string& key, const std::string& type, const std::string& fallback, const std::string& allowed,
            const char* doc) {
    if (!schema_ || read_.count(key)) return;
    schema_->push_back({section_, key, type, fallback, allowed, doc ? doc : "", models_});
  }

 public:
  /// A number as the messages and the schema print it (10 significant digits).
  static std::string fmt(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
  }

 private:
  std::string section_;
  const toml::table* table_ = nullptr;
  std::set<std::string> read_;
  Schema* schema_ = nullptr;
  std::string models_;
  std::vector<std::pair<std::string, std::string>> moved_;
};

}  // namespace snakecpp::config
