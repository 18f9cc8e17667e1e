#pragma once
/// \file bringup/config_offsets.hpp
/// Writing measured zero offsets into the user's config: `[bus] zero_offset` of the file passed as --config is set
/// to the new list, the rest of the file (comments, order, includes) left as it was (`snake-bringup watch
/// --write-offsets`).
///
/// Tutorial
/// --------
///     using namespace snakecpp::bringup;
///     std::string text = "[bus]\nids = [1, 2, 3]\nzero_offset = [0.0, 0.0, 0.0]  # rad\n";
///     text = set_table_key(text, "bus", "zero_offset", toml_number_list({0.01, -0.02, 0.0}));
///     // "[bus]\nids = [1, 2, 3]\nzero_offset = [0.010000, -0.020000, 0.000000]  # rad\n"
///     write_zero_offsets("robot.toml", {0.01, -0.02, 0.0});  // the same on the file, checked by loading it again
///
/// Where the key goes: if the file's [bus] table has `zero_offset`, its value (one line or an array over several
/// lines) is replaced; else the key is added right under the file's `[bus]` header; else a `[bus]` table with it is
/// appended. The keys of the including file override those of its includes (io/config/config.hpp), so the written
/// list is the one in force even when the robot's [bus] comes from an included file.
///
/// \warning Other spellings of the key (a dotted `bus.zero_offset = ...` at the top level, an inline `bus = {...}`
/// table) are not edited; the check after writing then fails and the file is left unchanged.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/io/config/config.hpp"

namespace snakecpp::bringup {

/// "[0.010000, -0.020000]": a TOML array of numbers with 6 decimals, each cut toward zero (so that a value within
/// [-pi, pi] stays within it when written).
inline std::string toml_number_list(const std::vector<double>& v) {
  std::string out = "[";
  char buf[32];
  for (std::size_t k = 0; k < v.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.6f", std::trunc(v[k] * 1e6) / 1e6);
    out += (k ? ", " : "") + std::string(buf);
  }
  return out + "]";
}

namespace detail {

/// The table a header line opens ("bus" for "[bus]  # ..."), or "" if the line is no header. "[[x]]" gives "[x]".
inline std::string table_header(const std::string& line) {
  std::size_t a = line.find_first_not_of(" \t");
  if (a == std::string::npos || line[a] != '[') return "";
  const bool array = line.compare(a, 2, "[[") == 0;
  const std::size_t open = a + (array ? 2 : 1);
  const std::size_t close = line.find(']', open);
  if (close == std::string::npos) return "";
  std::string name = line.substr(open, close - open);
  const std::size_t b = name.find_first_not_of(" \t"), e = name.find_last_not_of(" \t");
  name = b == std::string::npos ? "" : name.substr(b, e - b + 1);
  return array ? "[" + name + "]" : name;
}

/// Whether `line` assigns `key` ("key = ..." after optional blanks); sets `value_at` to the first character of the
/// value.
inline bool assigns(const std::string& line, const std::string& key, std::size_t& value_at) {
  const std::size_t a = line.find_first_not_of(" \t");
  if (a == std::string::npos || line.compare(a, key.size(), key) != 0) return false;
  std::size_t k = line.find_first_not_of(" \t", a + key.size());
  if (k == std::string::npos || line[k] != '=') return false;
  value_at = line.find_first_not_of(" \t", k + 1);
  if (value_at == std::string::npos) value_at = line.size();
  return true;
}

/// The end (one past) of the TOML value starting at text[at]: an array runs to its matching ']' (strings and
/// comments skipped, over lines), anything else to the end of its line or its comment.
inline std::size_t value_end(const std::string& text, std::size_t at) {
  if (at < text.size() && text[at] == '[') {
    int depth = 0;
    for (std::size_t i = at; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '#') {
        i = text.find('\n', i);
        if (i == std::string::npos) return text.size();
      } else if (c == '"' || c == '\'') {
        const std::size_t j = text.find(c, i + 1);
        if (j == std::string::npos) return text.size();
        i = j;
      } else if (c == '[') {
        ++depth;
      } else if (c == ']' && --depth == 0) {
        return i + 1;
      }
    }
    return text.size();
  }
  std::size_t e = text.find_first_of("#\n", at);
  if (e == std::string::npos) e = text.size();
  while (e > at && (text[e - 1] == ' ' || text[e - 1] == '\t')) --e;
  return e;
}

}  // namespace detail

/// `text` (a TOML document) with `key` of table [`table`] set to `value` (TOML text), as the file comment says.
inline std::string set_table_key(const std::string& text, const std::string& table, const std::string& key,
                                 const std::string& value) {
  std::string current;                        // the table of the line being looked at ("" = top level)
  std::size_t header_end = std::string::npos;  // just after the first [table] header line
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string line = text.substr(pos, eol - pos);
    const std::string h = detail::table_header(line);
    std::size_t value_at = 0;
    if (!h.empty()) {
      current = h;
      if (h == table && header_end == std::string::npos) header_end = std::min(eol + 1, text.size());
    } else if (current == table && detail::assigns(line, key, value_at)) {
      const std::size_t start = pos + value_at;
      return text.substr(0, start) + value + text.substr(detail::value_end(text, start));
    }
    pos = eol + 1;
  }
  if (header_end != std::string::npos) {
    std::string head = text.substr(0, header_end);
    if (head.back() != '\n') head += '\n';
    return head + key + " = " + value + "\n" + text.substr(header_end);
  }
  std::string out = text;
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out + "\n[" + table + "]\n" + key + " = " + value + "\n";
}

/// Sets `[bus] zero_offset` of the config file `path` to `offsets` (slot order). The new text is loaded as a config
/// first (includes resolved) and must give exactly these offsets; only then does it replace the file.
/// \throws BringupError (kUsage) if the file cannot be read or written, or the check fails (naming why).
inline void write_zero_offsets(const std::string& path, const std::vector<double>& offsets) {
  std::ifstream in(path);
  if (!in) throw BringupError(BringupExit::kUsage, "--config " + path + ": cannot read it to write the offsets");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = set_table_key(ss.str(), "bus", "zero_offset", toml_number_list(offsets));
  // Next to the original: its includes are relative to its folder.
  const std::string tmp = path + ".bringup-tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw BringupError(BringupExit::kUsage, "--config " + path + ": cannot write " + tmp);
  }
  try {
    const config::Config cfg = config::load_file(tmp);
    const std::vector<double>& got = cfg.bus.zero_offset;
    bool same = got.size() == offsets.size();
    for (std::size_t k = 0; same && k < got.size(); ++k) same = std::abs(got[k] - offsets[k]) <= 1.5e-6;
    if (!same) throw std::invalid_argument("the edited file does not give the measured [bus] zero_offset");
  } catch (const std::exception& e) {
    std::filesystem::remove(tmp);
    throw BringupError(BringupExit::kUsage, "--config " + path + ": offsets not written: " + e.what());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace snakecpp::bringup
