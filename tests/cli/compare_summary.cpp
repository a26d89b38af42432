// compare_summary EXPECTED.csv ACTUAL.csv [--rel R] [--abs A]
//
// Compares two summary.csv files (INTERFACES.md "Output files") for the golden tests:
// - the header rows are identical, and so are the numbers of rows and of cells in each row;
// - the `controller` and `uav` cells, and any cell that is not a number, are identical text;
// - an empty cell (no estimator, did not diverge) is empty in both;
// - numbers agree within |a - b| <= max(A, R * max(|a|, |b|)): relative R (default 1e-6) on
//   every number, absolute A (default 1e-9) near zero.
// Prints every difference as `ACTUAL:LINE: column NAME: ...`; exit 0 equal, 1 different,
// 2 usage or unreadable file.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Row = std::vector<std::string>;

bool readCsv(const std::string& path, std::vector<Row>& rows) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    Row cells;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    rows.push_back(cells);
  }
  return !in.bad();
}

// A finite number written in full (the whole cell is the number).
bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  double rel = 1e-6, abs_tol = 1e-9;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--rel" || a == "--abs") && i + 1 < argc) {
      double v = 0;
      if (!parseNumber(argv[++i], v) || v < 0) {
        std::cerr << "compare_summary: " << a << " needs a number >= 0\n";
        return 2;
      }
      (a == "--rel" ? rel : abs_tol) = v;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "compare_summary: unknown option '" << a << "'\n";
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 2) {
    std::cerr << "usage: compare_summary EXPECTED.csv ACTUAL.csv [--rel R] [--abs A]\n";
    return 2;
  }
  std::vector<Row> expected, actual;
  for (int k = 0; k < 2; ++k)
    if (!readCsv(files[k], k == 0 ? expected : actual)) {
      std::cerr << "compare_summary: cannot read " << files[k] << "\n";
      return 2;
    }
  const std::string& where = files[1];
  if (expected.empty() || actual.empty()) {
    std::cerr << where << ": " << (expected.empty() ? files[0] : where) << " is empty\n";
    return 1;
  }
  long differences = 0;
  auto report = [&](std::size_t line, const std::string& what) {
    if (++differences <= 50) std::cerr << where << ":" << line << ": " << what << "\n";
  };
  const Row& header = expected[0];
  if (actual[0] != header) report(1, "header differs from the golden's");
  if (actual.size() != expected.size())
    report(1, std::to_string(actual.size() - 1) + " rows, the golden has " + std::to_string(expected.size() - 1));

  double worst_rel = 0;
  const std::size_t rows = std::min(expected.size(), actual.size());
  for (std::size_t r = 1; r < rows; ++r) {
    const Row &e = expected[r], &a = actual[r];
    if (e.size() != a.size()) {
      report(r + 1, std::to_string(a.size()) + " cells, the golden has " + std::to_string(e.size()));
      continue;
    }
    for (std::size_t c = 0; c < e.size(); ++c) {
      const std::string name = c < header.size() ? header[c] : "#" + std::to_string(c + 1);
      const std::string shown = "column " + name + ": got '" + a[c] + "', the golden has '" + e[c] + "'";
      double x = 0, y = 0;
      const bool label = name == "controller" || name == "uav";
      if (label || !parseNumber(e[c], x) || !parseNumber(a[c], y)) {
        if (a[c] != e[c]) report(r + 1, shown);  // text, empty cells, nan: must be identical
        continue;
      }
      const double diff = std::abs(x - y), scale = std::max(std::abs(x), std::abs(y));
      if (diff > std::max(abs_tol, rel * scale)) report(r + 1, shown + " (relative difference " +
                                                              std::to_string(scale > 0 ? diff / scale : 0) + ")");
      if (scale > 0) worst_rel = std::max(worst_rel, diff / scale);
    }
  }
  if (differences) {
    std::cerr << where << ": " << differences << " difference(s) from " << files[0] << " (tolerance: relative "
              << rel << ", absolute " << abs_tol << ")\n";
    return 1;
  }
  std::cout << where << ": matches " << files[0] << " (" << rows - 1 << " rows; largest relative difference "
            << worst_rel << ")\n";
  return 0;
}
