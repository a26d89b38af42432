// Reading series files: see series_file.hpp.
#include "series_file.hpp"

#include "diagnostics.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace formation::sim {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t'; }

std::string shortField(const std::string& s) { return YamlReader::shortText(s); }

}  // namespace

SeriesTable readSeriesFile(const std::string& path, const std::string& key,
                           const std::vector<std::vector<std::string>>& headers,
                           const std::function<void(const std::string&)>& fail) {
  const std::string text = readInputFile(path, "series file '" + path + "'",
                                         SeriesLimits::max_bytes, "64 MiB for a series file", fail);
  return parseSeriesText(text, path, key, headers);
}

SeriesTable parseSeriesText(const std::string& text, const std::string& path,
                            const std::string& key,
                            const std::vector<std::vector<std::string>>& headers) {
  if (text.size() > SeriesLimits::max_bytes)
    throw InputError(path, 1, 1,
                     key + ": the series file is " + std::to_string(text.size()) +
                         " bytes, above the limit of " + std::to_string(SeriesLimits::max_bytes) +
                         " bytes (64 MiB for a series file)");
  SeriesTable table;
  table.path = path;
  table.digest = fnv1a64Hex(text);
  auto error = [&](int line, std::size_t column, const std::string& what) {
    throw InputError(path, line, static_cast<int>(column), key + ": " + what);
  };
  std::string expected;
  for (std::size_t i = 0; i < headers.size(); ++i)
    expected += (i ? " or " : "") + join(headers[i], ",");

  std::size_t pos = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // a UTF-8 byte-order mark
  int line = 0;
  std::size_t width = 0;
  std::size_t widest_header = 0;
  for (const auto& h : headers) widest_header = std::max(widest_header, h.size());
  std::vector<std::string> fields;
  std::vector<std::size_t> columns;  // 1-based column of each field's first character
  while (pos < text.size() || line == 0) {
    ++line;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::size_t stop = end;
    if (stop > pos && text[stop - 1] == '\r') --stop;
    const std::size_t line_start = (line == 1) ? 0 : pos;  // column 1 is the line's first byte
    // Split the line at commas; each field's spaces around it dropped. The fields are counted
    // first and at most one more than the header (or the widest header) allows are kept: a
    // line of 64 MiB of commas is refused without building 67 million strings.
    fields.clear();
    columns.clear();
    bool blank = true;
    std::size_t count = 1;
    for (std::size_t i = pos; i < stop; ++i) {
      if (!isBlank(text[i])) blank = false;
      if (text[i] == ',') ++count;
    }
    const std::size_t keep = (line == 1 ? widest_header : width) + 1;
    if (!blank) {
      std::size_t a = pos;
      for (;;) {
        std::size_t b = a;
        while (b < stop && text[b] != ',') ++b;
        std::size_t s = a, e = b;
        while (s < e && isBlank(text[s])) ++s;
        while (e > s && isBlank(text[e - 1])) --e;
        fields.emplace_back(text, s, e - s);
        columns.push_back((s < e ? s : a) - line_start + 1);
        if (b >= stop || fields.size() >= keep) break;
        a = b + 1;
      }
    }
    pos = end + 1;
    if (line == 1) {
      if (blank) error(1, 1, "the file is empty; expected the header " + expected);
      bool match = false;
      for (const auto& h : headers)
        if (fields == h) {
          match = true;
          table.columns = h;
        }
      if (!match)  // (shortField keeps at most 60 characters: the line is not copied whole)
        error(1, columns.empty() ? 1 : columns[0],
              "expected the header " + expected + ", got '" +
                  shortField(std::string(text, 0, std::min<std::size_t>(stop, 64))) + "'");
      width = table.columns.size();
      continue;
    }
    if (blank) continue;
    if (count != width)
      error(line, count < width ? stop - line_start + 1 : columns[width],
            "expected " + std::to_string(width) + " values (" + join(table.columns, ",") +
                "), got " + std::to_string(count));
    if (table.t.size() >= SeriesLimits::max_rows)
      error(line, 1,
            "more than " + std::to_string(SeriesLimits::max_rows) +
                " rows, above the limit of a series file");
    for (std::size_t k = 0; k < width; ++k) {
      const std::string& f = fields[k];
      double v = 0;
      const NumberText read = parseNumber(f, v);  // the YAML reader's rule (text.hpp)
      if (read == NumberText::not_a_number)
        error(line, columns[k],
              "column " + table.columns[k] + ": expected a number, got '" + shortField(f) + "'");
      if (read == NumberText::not_finite)
        error(line, columns[k],
              "column " + table.columns[k] + ": expected a finite number, got '" + shortField(f) +
                  "'");
      if (k == 0) {
        if (!table.t.empty() && !(v > table.t.back()))
          error(line, columns[k],
                "column t: " + formatDouble(v) + " s is not after the previous row's " +
                    formatDouble(table.t.back()) + " s (line " +
                    std::to_string(table.lines.back()) + "); t must increase strictly");
        table.t.push_back(v);
        table.lines.push_back(line);
      } else {
        table.values.push_back(v);
      }
    }
  }
  if (table.t.size() < 2)
    error(line, 1, "expected at least 2 rows of samples, got " + std::to_string(table.t.size()));
  if (!std::isfinite(table.t.back() - table.t.front()))
    error(table.lines.back(), 1,
          "column t: the time span " + formatDouble(table.t.front()) + " to " +
              formatDouble(table.t.back()) + " s is not a finite number of seconds");
  return table;
}

}  // namespace formation::sim
