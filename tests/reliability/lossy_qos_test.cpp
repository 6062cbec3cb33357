// Which QoS the control topics get from (stack.control_qos, timing mode), and that every reader the
// stack creates still matches its writers (issue 13, lossy links). One process, DDS domain 205.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <chrono>

#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "topics.hpp"

using namespace std::chrono_literals;
using namespace auv;

namespace {

constexpr dds_domainid_t kDomain = 205;

dds_reliability_kind_t reliability(const dds::Qos& q) {
  dds_reliability_kind_t kind = DDS_RELIABILITY_RELIABLE;
  dds_duration_t blocking = 0;
  REQUIRE(dds_qget_reliability(q.get(), &kind, &blocking));
  return kind;
}

io::RunConfig with_qos(io::ControlQos q) {
  io::RunConfig rc = io::load_run_config("fault1");
  rc.stack.control_qos = q;
  return rc;
}

}  // namespace

TEST_CASE("control topics: best-effort only in realtime with sensor_data, lockstep and telemetry stay reliable", "[qos]") {
  const io::RunConfig sensor = with_qos(io::ControlQos::kSensorData), reliable = with_qos(io::ControlQos::kReliable);
  const dds::StackProfiles realtime(sensor, false), lockstep(sensor, true), realtime_reliable(reliable, false),
      lockstep_reliable(reliable, true);
  CHECK(reliability(realtime.state) == DDS_RELIABILITY_BEST_EFFORT);
  CHECK(reliability(realtime.command) == DDS_RELIABILITY_BEST_EFFORT);
  for (const dds::StackProfiles* p : {&lockstep, &realtime_reliable, &lockstep_reliable}) {
    CHECK(reliability(p->state) == DDS_RELIABILITY_RELIABLE);
    CHECK(reliability(p->command) == DDS_RELIABILITY_RELIABLE);
  }
  for (const dds::StackProfiles* p : {&realtime, &lockstep, &realtime_reliable, &lockstep_reliable}) {
    CHECK(reliability(p->thruster_status) == DDS_RELIABILITY_RELIABLE);
    CHECK(reliability(p->controller_status) == DDS_RELIABILITY_RELIABLE);
    // Best-effort keeps the failsafes' inputs: the deadline and the controller's liveliness lease.
    dds_duration_t deadline = 0, lease = 0;
    dds_liveliness_kind_t kind{};
    CHECK(dds_qget_deadline(p->state.get(), &deadline));
    CHECK(deadline == DDS_MSECS(50));
    REQUIRE(dds_qget_liveliness(p->command.get(), &kind, &lease));
    CHECK(kind == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT);
    CHECK(lease == DDS_MSECS(200));
  }
  // Recorded topics' writers wait for a recorder that is behind in lockstep only, as long as the plant waits.
  CHECK_FALSE(realtime.recorder_backpressure);
  CHECK_FALSE(realtime_reliable.recorder_backpressure);
  REQUIRE(lockstep.recorder_backpressure);
  CHECK(*lockstep.recorder_backpressure == dds::from_seconds(sensor.stack.lockstep_timeout_s));
  // The recorder reads a topic with the profile of the same (config, mode): it has the writer's reliability.
  CHECK(reliability(dds::recorder_reader_qos(realtime.state)) == DDS_RELIABILITY_BEST_EFFORT);
  CHECK(reliability(dds::recorder_reader_qos(lockstep.state)) == DDS_RELIABILITY_RELIABLE);
}

TEST_CASE("the recorder of each mode and the tap match the state writer of each mode", "[qos][dds]") {
  const io::RunConfig rc = with_qos(io::ControlQos::kSensorData);
  const dds::StackProfiles realtime(rc, false), lockstep(rc, true);
  dds::DomainParticipant p(kDomain);
  dds::Topic<auv_msgs_VehicleState> topic(p, dds::kVehicleStateTopic);
  const dds::Qos tap = tap::tap_reader_qos(tap::writer_profile(tap::TopicId::kVehicleState));

  SECTION("realtime: best-effort writer") {
    const dds::Qos recorded = dds::recorded_writer_qos(realtime.state, realtime.recorder_backpressure);
    dds::DataWriter<auv_msgs_VehicleState> writer(p, topic, recorded);
    dds::DataReader<auv_msgs_VehicleState> recorder(p, topic, dds::recorder_reader_qos(realtime.state));
    dds::DataReader<auv_msgs_VehicleState> controller(p, topic, realtime.state);
    dds::DataReader<auv_msgs_VehicleState> tap_reader(p, topic, tap);
    CHECK(recorder.wait_for_writers(1, 5s));
    CHECK(controller.wait_for_writers(1, 5s));
    CHECK(tap_reader.wait_for_writers(1, 5s));
    // A monitor that took the lockstep profile would record nothing: why auv-monitor has --mode.
    dds::DataReader<auv_msgs_VehicleState> wrong(p, topic, dds::recorder_reader_qos(lockstep.state));
    CHECK_FALSE(wrong.wait_for_writers(1, 500ms));
  }
  SECTION("lockstep: reliable writer, reliable recorder (it loses no sample)") {
    const dds::Qos recorded = dds::recorded_writer_qos(lockstep.state, lockstep.recorder_backpressure);
    dds::DataWriter<auv_msgs_VehicleState> writer(p, topic, recorded);
    dds::DataReader<auv_msgs_VehicleState> recorder(p, topic, dds::recorder_reader_qos(lockstep.state));
    dds::DataReader<auv_msgs_VehicleState> tap_reader(p, topic, tap);
    CHECK(recorder.wait_for_writers(1, 5s));
    CHECK(tap_reader.wait_for_writers(1, 5s));
  }
}
