#pragma once
/// A recorded navigation track, read back for auv-nav replay: each row's simulated time, pose η
/// (NED: m, rad) and body velocity ν (m/s, rad/s). Reads a run's timeseries.csv or a stack's
/// topics/vehicle_state.csv: both name their columns t, x, y, z, phi, theta, psi, u, v, w, p, q, r
/// (other columns are ignored). No DDS.
#include <string>
#include <vector>

#include "auv/core/types.hpp"

namespace auv::nav {

/// One recorded navigation solution.
struct NavRow {
  double t = 0.0;           ///< simulated time (s)
  Vec6 eta = Vec6::Zero();  ///< pose, NED (m, rad)
  Vec6 nu = Vec6::Zero();   ///< body velocity (m/s, rad/s)
};

/// Reads the rows of a track; throws std::runtime_error naming the file, the line and the reason
/// (a missing column, a non-finite or unparsable number, times that do not rise, no rows).
std::vector<NavRow> read_track(const std::string& path);
/// The same from text; `file` names it in errors.
std::vector<NavRow> parse_track(const std::string& text, const std::string& file);

}  // namespace auv::nav
