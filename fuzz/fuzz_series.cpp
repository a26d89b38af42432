// libFuzzer target: the series file reader (parseSeriesText, what readSeriesFile does with a
// file's bytes), with the headers of a wind component (t,x,y,z) and of a leader (t,x,y,z or
// t,x,y,z,yaw), chosen by the parity of the input's length. Any input must be read or refused with an
// InputError; what is read must hold the reader's promises (series_file.hpp): a header of the
// list, at least 2 rows and at most SeriesLimits::max_rows, t strictly increasing with a finite
// span, every value finite, one line number per row. Anything else (a crash, another
// exception, a broken promise, a hang, an allocation past -rss_limit_mb) is a finding. See
// fuzz/README.md.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "diagnostics.hpp"
#include "series_file.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace formation::sim;
  static const std::vector<std::vector<std::string>> wind = {{"t", "x", "y", "z"}};
  static const std::vector<std::vector<std::string>> leader = {{"t", "x", "y", "z"}, {"t", "x", "y", "z", "yaw"}};
  const std::string text(reinterpret_cast<const char*>(data), size);
  const bool as_leader = (size & 1) != 0;
  SeriesTable tab;
  try {
    tab = parseSeriesText(text, "w.csv", as_leader ? "leader" : "wind[0]", as_leader ? leader : wind);
  } catch (const InputError& e) {
    require(e.line >= 1 && e.column >= 1);
    return 0;
  }
  require(tab.columns.size() >= 4 && tab.columns[0] == "t");
  require(tab.rows() >= 2 && tab.rows() <= SeriesLimits::max_rows);
  require(tab.values.size() == tab.rows() * tab.width());
  require(tab.lines.size() == tab.rows());
  for (std::size_t i = 0; i < tab.rows(); ++i) {
    require(std::isfinite(tab.t[i]));
    if (i > 0) require(tab.t[i] > tab.t[i - 1] && tab.lines[i] > tab.lines[i - 1]);
  }
  require(std::isfinite(tab.t.back() - tab.t.front()));
  for (const double v : tab.values) require(std::isfinite(v));
  return 0;
}
