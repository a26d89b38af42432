// The pieces batch and merge share (batch_folder.hpp).
#include "batch_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "text.hpp"

namespace formation::sim {

namespace fs = std::filesystem;

std::string runsCsv(const std::string& header, const std::vector<RunRow>& rows) {
  std::string o = header;
  for (const auto& r : rows) {
    o += r.line;
    o += '\n';
  }
  return o;
}

void printAggregate(std::ostream& out, const std::string& aggregate) {
  std::istringstream in(aggregate);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = splitCsvLine(line);
  const std::size_t first_stat =
      static_cast<std::size_t>(std::find(names.begin(), names.end(), "controller") - names.begin());
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> head(names.begin(), names.begin() + static_cast<long>(first_stat));
  for (const char* h :
       {"controller", "runs", "mean[m]", "std[m]", "median[m]", "p95[m]", "max[m]", "diverged"})
    head.push_back(h);
  table.push_back(head);
  auto g4 = [](const std::string& f) {
    if (f.empty()) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", std::strtod(f.c_str(), nullptr));
    return std::string(b);
  };
  while (std::getline(in, line)) {
    std::vector<std::string> f = splitCsvLine(line);
    for (auto& x : f)  // unquote for display
      if (x.size() >= 2 && x.front() == '"' && x.back() == '"') {
        std::string u;
        for (std::size_t k = 1; k + 1 < x.size(); ++k)
          if (!(x[k] == '"' && x[k + 1] == '"')) u += x[k];
        x = u;
      }
    std::vector<std::string> row(f.begin(), f.begin() + static_cast<long>(first_stat));
    const std::size_t c = first_stat;
    row.push_back(f[c]);
    row.push_back(f[c + 1]);
    for (std::size_t k = c + 4; k <= c + 8; ++k) row.push_back(g4(f[k]));
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f%%", 100 * std::strtod(f[c + 9].c_str(), nullptr));
    row.push_back(pct);
    table.push_back(row);
  }
  std::vector<std::size_t> width(head.size(), 0);
  for (const auto& r : table)
    for (std::size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  for (const auto& r : table) {
    std::string l;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::string pad(width[k] - r[k].size(), ' ');
      l += (k ? "  " : "") + (k < first_stat + 1 ? r[k] + pad : pad + r[k]);
    }
    out << l << "\n";
  }
}

void linkPath(const fs::path& from, const fs::path& to, bool hidden) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(from, ec);
  if (fs::is_directory(st)) {
    linkTree(from, to, {}, hidden);
  } else if (fs::is_symlink(st)) {
    fs::copy_symlink(from, to);
  } else if (::link(from.c_str(), to.c_str()) != 0) {
    if (errno != EXDEV && errno != EPERM && errno != EMLINK && errno != ENOTSUP &&
        errno != EOPNOTSUPP)
      throw std::runtime_error("cannot link " + from.string() + " to " + to.string() + ": " +
                               std::strerror(errno));
    fs::copy_file(from, to);
  }
}

void linkTree(const fs::path& from, const fs::path& to, const std::vector<std::string>& skip,
              bool hidden) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) throw std::runtime_error("cannot create " + to.string() + ": " + ec.message());
  fs::directory_iterator it(from, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || (name[0] == '.' && !hidden) ||
        std::find(skip.begin(), skip.end(), name) != skip.end())
      continue;
    std::error_code e2;
    if (fs::exists(fs::symlink_status(to / name, e2))) continue;
    linkPath(it->path(), to / name, hidden);
  }
  if (ec) throw std::runtime_error("cannot read the folder " + from.string() + ": " + ec.message());
}

void stageKept(const fs::path& dir, const fs::path& staging,
               const std::vector<std::string>& names) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  fs::directory_iterator it(dir, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    std::error_code e2;
    if (fs::exists(fs::symlink_status(staging / name, e2))) continue;
    if (name == ".partial")
      linkTree(it->path(), staging / name);
    else
      linkPath(it->path(), staging / name, true);
  }
  if (ec) throw std::runtime_error("cannot read the folder " + dir.string() + ": " + ec.message());
}

}  // namespace formation::sim
