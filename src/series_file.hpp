#pragma once
// Series files (INTERFACES.md "Measured disturbances and reference paths"): CSV samples of a
// wind component of `type: series` or of `leader: {type: series}`, read once when the scenario
// is loaded. Every problem is an InputError: about the file as a whole (missing, not a
// regular file, too large) through `fail`, which reports it at the scenario's `file:` key;
// about its content at the CSV's own FILE:LINE:COLUMN.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace formation::sim {

/// Limits of one series file (INTERFACES.md "Limits"), checked before anything is kept.
struct SeriesLimits {
  static constexpr std::uintmax_t max_bytes = 64u << 20;  ///< 64 MiB
  static constexpr std::size_t max_rows = 1000000;        ///< data rows
};

/// The samples of a series file: the header's columns (t first), the data row by row.
struct SeriesTable {
  std::string path;                  ///< as reported in messages
  std::vector<std::string> columns;  ///< the header, e.g. t, x, y, z
  std::vector<double> t;             ///< the first column [s], strictly increasing
  std::vector<double> values;        ///< the other columns, row by row: rows x (columns - 1)
  std::vector<int> lines;            ///< the CSV line of each row (1-based; the header is line 1)
  std::string digest;                ///< FNV-1a 64 of the file's bytes as read (fnv1a64Hex)
  std::size_t rows() const { return t.size(); }
  std::size_t width() const { return columns.size() - 1; }
};

/// The content of a series file, `text`, read as readSeriesFile reads the file `path` (which
/// names it in messages; nothing is opened): at most SeriesLimits::max_bytes. The fuzzer's entry.
SeriesTable parseSeriesText(const std::string& text, const std::string& path,
                            const std::string& key,
                            const std::vector<std::vector<std::string>>& headers);

/// Reads the CSV file `path`. Its header must be one of `headers` (each a list of column
/// names, the first `t`); the data rows hold as many finite numbers, `t` strictly increasing,
/// at least 2 rows, at most SeriesLimits::max_rows. Spaces around a field, CRLF line ends, a
/// UTF-8 byte-order mark and blank lines are accepted. `key` (e.g. "wind[0]") starts every
/// message. File-level errors go to `fail` (which must throw).
SeriesTable readSeriesFile(const std::string& path, const std::string& key,
                           const std::vector<std::vector<std::string>>& headers,
                           const std::function<void(const std::string&)>& fail);

}  // namespace formation::sim
