#pragma once
/// \file io/config/document.hpp
/// The TOML document of a config: parsing, `include`, `replace`, and dotted-key overrides, before any section is
/// read.
///
/// Tutorial
/// --------
///     toml::table doc = snakecpp::config::read_document(text, "examples/tracking.toml");
///     snakecpp::config::apply_override(doc, "control.kv", toml::value<double>(0.5));
///
///     # a file that includes another
///     include = ["tracking.toml"]      # merged first, paths relative to this file; this file's keys win
///     replace = ["target"]             # these tables of the included files are dropped, not merged
///     [target]
///     type = "waypoints"               # a whole new [target], none of the included one's keys left over
///
/// Why `replace`: tables merge key by key, so an including file could not swap a linear [target] for waypoints
/// (the included w_e and t_end would stay, and a linear-only key under type = "waypoints" is an error).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/io/config/table_reader.hpp"

namespace snakecpp::config {

namespace detail {

inline void merge_into(toml::table& base, const toml::table& over) {
  for (const auto& [k, v] : over) {
    if (v.is_table() && base.get(k) && base.get(k)->is_table()) merge_into(*base.get(k)->as_table(), *v.as_table());
    else base.insert_or_assign(k, v);
  }
}

/// The file names of a top-level array-of-strings key (`include`, `replace`).
inline std::vector<std::string> names_of(const toml::table& doc, const char* key, const char* what) {
  std::vector<std::string> out;
  const toml::node* node = doc.get(key);
  if (!node) return out;
  if (auto s = node->value<std::string>()) {
    out.push_back(*s);
  } else if (const toml::array* a = node->as_array()) {
    for (size_t i = 0; i < a->size(); ++i) {
      auto s = a->get(i)->value<std::string>();
      if (!s) TableReader::fail(std::string(key) + "[" + std::to_string(i) + "] must be " + what);
      out.push_back(*s);
    }
  } else {
    TableReader::fail(std::string(key) + " must be " + what + " or an array of them");
  }
  return out;
}

}  // namespace detail

/// Parses TOML `text` (from the file `source`, "" for a string) and resolves `include` and `replace`.
/// \throws ConfigError naming the file, line and column of a syntax error, or the include that fails.
inline toml::table read_document(const std::string& text, const std::filesystem::path& source, int depth = 0) {
  if (depth > 8) TableReader::fail("include nesting deeper than 8 (a cycle?)");
  toml::table doc;
  try {
    doc = source.empty() ? toml::parse(text) : toml::parse(text, source.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << "config: " << (source.empty() ? std::string("<string>") : source.string()) << ":" << e.source().begin.line
      << ":" << e.source().begin.column << ": " << e.description();
    throw ConfigError(s.str());
  }
  const std::vector<std::string> files = detail::names_of(doc, "include", "a file name");
  const std::vector<std::string> replaced = detail::names_of(doc, "replace", "a table name");
  if (files.empty()) {
    if (!replaced.empty()) TableReader::fail("replace names tables of included files, and this file includes none");
    return doc;
  }
  toml::table merged;
  for (const auto& f : files) {
    std::filesystem::path p = f;
    if (p.is_relative()) p = (source.empty() ? std::filesystem::current_path() : source.parent_path()) / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      TableReader::fail("include: " + p.string() + (std::filesystem::exists(p, ec) ? " is not a regular file" : " does not exist"));
    std::ifstream in(p);
    if (!in) TableReader::fail("include: cannot open " + p.string());
    std::stringstream ss;
    ss << in.rdbuf();
    detail::merge_into(merged, read_document(ss.str(), p, depth + 1));
  }
  for (const auto& t : replaced) {
    if (!merged.get(t)) TableReader::fail("replace: no included file has a [" + t + "] table");
    merged.erase(t);
  }
  doc.erase("include");
  doc.erase("replace");
  detail::merge_into(merged, doc);
  return merged;
}

/// Sets `dotted` ("section.key") of `doc` to `value`, creating the table if needed: the command line's
/// `--set control.kv=0.5` and the campaigns' grid points. The config reader then checks the value like any other.
/// \throws ConfigError on a key that is not "section.key".
inline void apply_override(toml::table& doc, const std::string& dotted, const toml::node& value) {
  const auto dot = dotted.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == dotted.size() || dotted.find('.', dot + 1) != std::string::npos)
    TableReader::fail("override \"" + dotted + "\" must be section.key (e.g. control.kv)");
  const std::string section = dotted.substr(0, dot), key = dotted.substr(dot + 1);
  toml::node* t = doc.get(section);
  if (!t) {
    doc.insert(section, toml::table{});
    t = doc.get(section);
  }
  if (!t->is_table()) TableReader::fail("override " + dotted + ": [" + section + "] is not a table");
  t->as_table()->insert_or_assign(key, value);
}

/// Parses the value text of an override ("0.5", "[1, 2]", "\"clamped\"", "true") as TOML.
/// \throws ConfigError naming the override.
inline toml::table override_value(const std::string& dotted, const std::string& value_text) {
  try {
    return toml::parse("v = " + value_text);
  } catch (const toml::parse_error& e) {
    TableReader::fail("override " + dotted + " = " + value_text + ": not a TOML value (" +
                      std::string(e.description()) + ")");
  }
}

}  // namespace snakecpp::config
