#include "replay_file.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace auv::nav {
namespace {

// The columns a track needs, in NavRow order: t, then η, then ν (the recorder's and timeseries.csv's names).
constexpr std::array<const char*, 13> kColumns{"t", "x", "y", "z", "phi", "theta", "psi",
                                               "u", "v", "w", "p",   "q",     "r"};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& why) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + why);
}

}  // namespace

std::vector<NavRow> parse_track(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) fail(file, 1, "empty file (expected a header naming t, x..psi, u..r)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line);
  std::array<std::size_t, kColumns.size()> at{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    bool found = false;
    for (std::size_t h = 0; h < header.size() && !found; ++h)
      if (header[h] == kColumns[c]) {
        at[c] = h;
        found = true;
      }
    if (!found) fail(file, 1, std::string("no column '") + kColumns[c] + "' (a run's timeseries.csv or topics/vehicle_state.csv has it)");
  }
  std::vector<NavRow> rows;
  std::size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      fail(file, n, std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()));
    std::array<double, kColumns.size()> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::string& s = cells[at[c]];
      char* end = nullptr;
      errno = 0;
      v[c] = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v[c]))
        fail(file, n, std::string("column ") + kColumns[c] + ": expected a finite number, got '" + s + "'");
    }
    NavRow r;
    r.t = v[0];
    for (int i = 0; i < 6; ++i) {
      r.eta[i] = v[static_cast<std::size_t>(1 + i)];
      r.nu[i] = v[static_cast<std::size_t>(7 + i)];
    }
    if (!rows.empty() && !(r.t > rows.back().t))
      fail(file, n, "time must rise from row to row (got t = " + cells[at[0]] + " after " + std::to_string(rows.back().t) + ")");
    rows.push_back(r);
  }
  if (rows.empty()) fail(file, n, "no rows");
  return rows;
}

std::vector<NavRow> read_track(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_track(ss.str(), path);
}

}  // namespace auv::nav
