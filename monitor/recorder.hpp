#pragma once
/// Records every topic of a run and joins the samples into the run folder's timeseries rows.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "auv/dds/conversion.hpp"
#include "auv/io/run_folder.hpp"

namespace auv::monitor {

/// Everything the monitor received (and published), in arrival order per topic.
class Recorder {
 public:
  /// Keeps one sample of each topic.
  void add(const dds::StateSample& s);
  void add(const dds::CommandSample& s);            ///< see add(StateSample)
  void add(const dds::ThrusterStatusSample& s);     ///< see add(StateSample)
  void add(const dds::ControllerStatusSample& s);   ///< see add(StateSample)
  void add(const dds::FaultSample& s);              ///< see add(StateSample)
  void add(const dds::HealthSample& s);             ///< the monitor's own verdicts

  /// The fault events received, by event_id (the timeline the plant was given).
  FaultSchedule fault_schedule() const;
  /// Joins controller status, state and thruster status by simulated time (one row per control
  /// step). Rows lacking a part are skipped and counted in *incomplete.
  std::vector<io::TimeseriesRow> rows(const ReferenceParams& reference, std::size_t* incomplete = nullptr) const;
  /// Writes topics/<topic>.csv for every topic into dir (created).
  void write_topics(const std::string& dir) const;
  /// Samples received per topic, for the log.
  std::string summary() const;

 private:
  std::vector<dds::StateSample> states_;
  std::vector<dds::CommandSample> commands_;
  std::vector<dds::ThrusterStatusSample> thruster_;
  std::vector<dds::ControllerStatusSample> controller_;
  std::map<int, dds::FaultSample> faults_;
  std::vector<dds::HealthSample> health_;
};

/// The join key of a simulated time: microseconds, exact for the plant's grid.
std::int64_t time_key(double sim_time_s);

}  // namespace auv::monitor
