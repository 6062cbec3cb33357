#pragma once
/// The health monitor: listens to every topic, judges liveliness and alarms, publishes
/// HealthStatus, records every topic into the run folder (run.mcap, and topics/*.csv on request)
/// as samples come, and at the end writes timeseries and metrics.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auv/dds/dds.hpp"
#include "auv/dds/instance_deadline.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "health_evaluator.hpp"
#include "recorder.hpp"
#include "run_results.hpp"
#include "segment.hpp"

namespace auv::monitor {

/// The monitor process's node.
class MonitorNode {
 public:
  /// Creates the readers (their QoS matching the writers of a lockstep or realtime stack) and the health writer;
  /// throws std::runtime_error on DDS setup failure.
  /// csv_topics: also stream topics/*.csv (the recording's CSV export, as the run goes).
  /// partitions: those of every vehicle it will monitor (a fleet's, see add_vehicle); none given: config's own.
  MonitorNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::string out_dir, bool lockstep,
              bool csv_topics = false, std::optional<std::vector<std::string>> partitions = std::nullopt);
  /// One more vehicle of a fleet on the same domain (before run()): its samples (by vehicle_id) are
  /// recorded into its own run folder out_dir and judged against its own configuration, and it gets
  /// its own HealthStatus instance. The readers' QoS is the first vehicle's: throws
  /// std::invalid_argument for a vehicle_id already monitored, a configuration whose QoS differs, or one
  /// whose partition (stack.own_partition) is not among the constructor's.
  void add_vehicle(const io::RunConfig& config, std::string out_dir);
  /// Claims its segment of each vehicle's run folder, streams every topic into it until a stop
  /// signal, then writes the rest of each folder; returns the exit status (1 if any vehicle failed).
  int run();

 private:
  /// What the monitor keeps for one vehicle: its configuration, recording and verdicts.
  struct Vehicle {
    /// own_health_parent: a publisher in the vehicle's own partitions (a fleet's vehicle-K) for a
    /// HealthStatus writer of its own, so a reader there hears this vehicle's health only; none: the
    /// monitor's shared writer.
    Vehicle(const io::RunConfig& c, std::string dir, std::optional<dds::Publisher> own_health_parent,
            const dds::Topic<auv_msgs_HealthStatus>& health_topic);
    io::RunConfig config;
    std::string out_dir;
    RunSegment segment;  // where this vehicle is recorded (chosen in run())
    Recorder recorder;
    std::optional<RunResults> results;  // the run folder, written as the samples come (from run())
    HealthEvaluator evaluator;
    std::uint64_t health_seq = 0;
    std::uint32_t last_alarms = 0;
    std::optional<dds::HealthSample> last_health;  // the last one published
    bool stream_failed = false;  // some append failed (what did not go is held and tried again)
    bool seen_controller = false, seen_plant = false;
    // Monotonic ns of the newest controller / plant / fault sample of this vehicle (0: none yet):
    // in a fleet a reader's liveliness counts every vehicle's writers, so each vehicle is judged alive
    // only while its own samples keep coming within the liveliness lease.
    std::int64_t last_controller_ns = 0, last_plant_ns = 0, last_faults_ns = 0;
    // This vehicle's instances of the state and command topics (0: none taken yet): the readers'
    // deadline misses are judged per vehicle, as another vehicle's silence is not this one's miss.
    dds::InstanceDeadlines::Own state_instance, command_instance;
    std::optional<dds::Publisher> health_parent;  // in the vehicle's partitions, when they are not all the monitor's
    std::optional<dds::DataWriter<auv_msgs_HealthStatus>> own_health_writer;  // on health_parent
    /// A sample taken of this vehicle goes into its recording and, once the run folder is open, its results.
    template <class S>
    void record(const S& s) {
      recorder.add(s);
      if (results) results->add(s);
    }
    /// An update of the evaluator's motion estimator, scored in the results.
    void score(const std::optional<FdiUpdate>& u) {
      if (u && results) results->add(*u);
    }
  };
  /// A vehicle for this configuration, with its own HealthStatus writer when its partitions are not the monitor's.
  std::unique_ptr<Vehicle> make_vehicle(const io::RunConfig& config, std::string out_dir);
  /// Completes one vehicle's recording and writes the rest of its run folder; its exit status.
  int finish_vehicle(Vehicle& v);
  /// The vehicle whose samples carry this id, or null (another fleet's vehicle: ignored).
  Vehicle* vehicle(std::int32_t vehicle_id);
  void drain();
  /// Sleeps until deadline_ns (monotonic), publishing health at once whenever a writer's liveliness changes.
  void wait_until(std::int64_t deadline_ns);
  /// Appends the new samples to the recording (and topics files); a failed write is logged, never fatal.
  void stream();
  /// dds::take_valid over reader: valid samples of a monitored vehicle go to on_sample(vehicle, sample),
  /// refused ones are counted; with deadlines, the sample's instance is noted as the vehicle's `own`. With
  /// more, it takes about kDrainSlice samples and *more says whether the reader may hold more.
  template <class Msg, class F>
  void take_mine(dds::DataReader<Msg>& reader, F&& on_sample, const dds::InstanceDeadlines* deadlines = nullptr,
                 dds::InstanceDeadlines::Own Vehicle::*own = nullptr, bool* more = nullptr);
  /// Publishes each vehicle's HealthStatus when forced (the fixed rate) or when an alarm bit or a
  /// liveliness flag differs from the last one published.
  void publish_health(bool force);

  io::RunConfig config_;
  dds::DomainParticipant& participant_;
  std::string out_dir_;
  bool csv_topics_ = false;
  dds::StackProfiles qos_;  // the periodic topics' QoS, from this configuration
  std::vector<std::string> partitions_;  // every monitored vehicle's (none: the default partition)
  dds::PubSub pubsub_;  // every writer and reader below lives in its partitions
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ThrusterStatus> thruster_topic_;
  dds::Topic<auv_msgs_ControllerStatus> controller_topic_;
  dds::Topic<auv_msgs_FaultCommand> fault_topic_;
  dds::Topic<auv_msgs_HealthStatus> health_topic_;
  dds::InstanceDeadlines state_deadlines_, command_deadlines_;  // per vehicle's instance
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader_;
  dds::DataReader<auv_msgs_ThrusterStatus> thruster_reader_;
  dds::DataReader<auv_msgs_ControllerStatus> controller_reader_;
  dds::DataReader<auv_msgs_FaultCommand> fault_reader_;
  dds::DataWriter<auv_msgs_HealthStatus> health_writer_;  // the vehicles' in the monitor's partitions
  dds::WaitSet liveliness_waitset_;  // wakes the loop on any reader's liveliness change
  std::vector<std::unique_ptr<Vehicle>> vehicles_;  // the first is the constructor's
  std::uint64_t rejected_ = 0;
  node::RateLimiter reject_log_;  // the refused-sample warning, at most once a second
  node::RateLimiter write_error_log_;
  bool qos_mismatch_reported_ = false;  // a writer this monitor cannot read was reported (once)
  /// Logs, once, a state or command writer whose QoS this monitor's readers refuse (the wrong --mode).
  void report_qos_mismatch();
};

}  // namespace auv::monitor
