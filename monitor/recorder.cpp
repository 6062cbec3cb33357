#include "recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "auv/core/controller.hpp"
#include "auv/dds/msg_fields.hpp"

namespace auv::monitor {
namespace {

template <class T>
struct IsBoolArray : std::false_type {};
template <std::size_t N>
struct IsBoolArray<std::array<bool, N>> : std::true_type {};

// One CSV cell per value of a core field, each after a comma; the table says how many.
template <class W, class C>
void put_value(std::string& b, const C& c) {
  if constexpr (std::is_same_v<C, std::string>) {
    std::string v = c;
    for (char& ch : v)
      if (ch == ',' || ch == '\n') ch = ';';  // one cell, one line
    b += ',';
    b += v;
  } else if constexpr (dds::detail::IsOptional<C>::value) {
    if (c) put_value<W>(b, *c);
    else b.append(std::is_array_v<W> ? std::extent_v<W> : 1, ',');  // no value yet: empty cells, never a made-up one
  } else if constexpr (std::is_enum_v<C>) {
    b += ',';
    b += dds::EnumNames<C>::name(c);
  } else if constexpr (std::is_same_v<C, bool>) {
    b += c ? ",1" : ",0";
  } else if constexpr (std::is_floating_point_v<C>) {
    io::append_csv_number(b, c);
  } else if constexpr (std::is_integral_v<C>) {
    b += fmt::format(",{}", c);
  } else if constexpr (IsBoolArray<C>::value) {
    for (bool f : c) b += f ? ",1" : ",0";
  } else {
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(c.size()); ++i) io::append_csv_number(b, c[i]);
  }
}

// The columns of Msg's topics/*.csv, from its description.
template <class Msg>
std::string csv_header() {
  std::string h;
  dds::for_each_field<Msg>([&](const auto& f) {
    using W = typename std::decay_t<decltype(f)>::Wire;
    if constexpr (std::decay_t<decltype(f)>::kind() == dds::FieldKind::kArray) {
      for (std::size_t i = 0; i < std::extent_v<W>; ++i)
        h += f.elems ? fmt::format(",{}", f.elems[i]) : fmt::format(",{}{}", f.column(), i + 1);
    } else {
      h += fmt::format(",{}", f.column());
    }
  });
  h.erase(0, 1);  // the first column has no comma before it
  return h + '\n';
}

// One line of Msg's topics/*.csv.
template <class Msg>
void append_row(std::string& b, const typename dds::MsgDesc<Msg>::Sample& s) {
  std::string line;
  dds::for_each_field<Msg>([&](const auto& f) { put_value<typename std::decay_t<decltype(f)>::Wire>(line, f.core(s)); });
  b.append(line, 1, std::string::npos);
  b += '\n';
}

}  // namespace

std::int64_t time_key(double t) { return std::llround(t * 1e6); }

void Recorder::add(const dds::StateSample& s) {
  states_.push_back(s);
  ++received_.states;
  if (const auto [it, added] = state_time_.insert_or_assign(s.seq, s.state.t); added) {
    state_time_order_.push_back(s.seq);
    if (state_time_order_.size() > kStateTimes) {
      state_time_.erase(state_time_order_.front());
      state_time_order_.pop_front();
    }
  }
  last_sim_time_ = s.state.t;
}
void Recorder::add(const dds::CommandSample& s) {
  commands_.push_back(s);
  ++received_.commands;
}
void Recorder::add(const dds::ThrusterStatusSample& s) {
  thruster_.push_back(s);
  ++received_.thruster;
}
void Recorder::add(const dds::ControllerStatusSample& s) {
  controller_.push_back(s);
  ++received_.controller;
}
void Recorder::add(const dds::FaultSample& s) { faults_[s.event_id] = s; }
void Recorder::add(const dds::HealthSample& s) {
  health_.push_back(s);
  health_time_.push_back(last_sim_time_);
  ++received_.health;
}

FaultSchedule Recorder::fault_schedule() const {
  FaultSchedule f;
  for (const auto& [id, s] : faults_) f.add(s.event);
  return f;
}

Recorder::~Recorder() {
  for (Stream* f : {&state_file_, &command_file_, &thruster_file_, &controller_file_, &fault_file_, &health_file_})
    if (f->fd >= 0) ::close(f->fd);
}

void Recorder::append(Stream& s, const std::string& text) {
  // One write() per batch: the kernel holds the whole lines once it returns, whatever kills us next.
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(s.fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(fmt::format("{}: cannot write: {}", s.path, std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
}

template <class Msg, class Samples>
void Recorder::open_topic(Stream& s, const std::string& dir, const Samples& samples) {
  s.path = (std::filesystem::path(dir) / dds::MsgDesc<Msg>::kCsvFile).string();
  if (s.fd >= 0) ::close(s.fd);
  s.fd = ::open(s.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (s.fd < 0) throw std::runtime_error(fmt::format("{}: cannot create: {}", s.path, std::strerror(errno)));
  append(s, csv_header<Msg>());
  s.written = 0;
  flush_topic<Msg>(s, samples);
}

template <class Msg, class Samples>
void Recorder::flush_topic(Stream& s, const Samples& samples) {
  if (s.written == samples.size()) return;
  std::string b;
  for (std::size_t i = s.written; i < samples.size(); ++i) append_row<Msg>(b, samples[i]);
  append(s, b);
  s.written = samples.size();
}

void Recorder::stream_topics(const std::string& dir) {
  std::filesystem::create_directories(dir);
  open_topic<auv_msgs_VehicleState>(state_file_, dir, states_);
  open_topic<auv_msgs_ThrusterCommand>(command_file_, dir, commands_);
  open_topic<auv_msgs_ThrusterStatus>(thruster_file_, dir, thruster_);
  open_topic<auv_msgs_ControllerStatus>(controller_file_, dir, controller_);
  open_topic<auv_msgs_FaultCommand>(fault_file_, dir, std::vector<dds::FaultSample>{});
  fault_rows_written_.clear();
  open_topic<auv_msgs_HealthStatus>(health_file_, dir, health_);
  streaming_ = true;
  flush();
}

void Recorder::record(const std::string& path, const std::vector<record::RunAttachment>& attachments) {
  mcap_.open(path, "auv-monitor", attachments);
  recorded_ = {};
  fault_json_recorded_.clear();
  flush_recording();
}

void Recorder::flush_recording() {
  if (!mcap_.is_open()) return;
  // Simulated time is the log time; wall time the writer's stamp where the sample has one, else now.
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch()).count();
  for (; recorded_.states < states_.size(); ++recorded_.states) {
    const auto& s = states_[recorded_.states];
    mcap_.write<auv_msgs_VehicleState>(s, s.state.t, s.stamp_ns);
  }
  for (; recorded_.commands < commands_.size(); ++recorded_.commands) {
    const auto& s = commands_[recorded_.commands];
    const auto at = state_time_.find(s.state_seq);
    mcap_.write<auv_msgs_ThrusterCommand>(s, at != state_time_.end() ? at->second : last_sim_time_, s.stamp_ns);
  }
  for (; recorded_.thruster < thruster_.size(); ++recorded_.thruster) {
    const auto& s = thruster_[recorded_.thruster];
    mcap_.write<auv_msgs_ThrusterStatus>(s, s.sim_time, s.stamp_ns);
  }
  for (; recorded_.controller < controller_.size(); ++recorded_.controller) {
    const auto& s = controller_[recorded_.controller];
    mcap_.write<auv_msgs_ControllerStatus>(s, s.sim_time, now);
  }
  for (const auto& [id, f] : faults_) {  // a new event, or one whose content changed
    std::string json = dds::to_json<auv_msgs_FaultCommand>(f);
    auto [it, added] = fault_json_recorded_.try_emplace(id, json);
    if (!added && it->second == json) continue;
    it->second = std::move(json);
    mcap_.write<auv_msgs_FaultCommand>(f, last_sim_time_, now);
  }
  for (; recorded_.health < health_.size(); ++recorded_.health) {
    const auto& s = health_[recorded_.health];
    mcap_.write<auv_msgs_HealthStatus>(s, health_time_[recorded_.health], s.stamp_ns);
  }
  mcap_.flush();
}

void Recorder::finish() {
  flush();
  const auto start = std::chrono::steady_clock::now();
  if (mcap_.is_open()) mcap_.close();
  recording_ns_ += (std::chrono::steady_clock::now() - start).count();
}

void Recorder::flush_sinks() {
  const auto mono = [] { return std::chrono::steady_clock::now().time_since_epoch().count(); };
  const std::int64_t t0 = mono();
  flush_recording();
  const std::int64_t t1 = mono();
  recording_ns_ += t1 - t0;
  if (!streaming_) return;
  struct CsvTimer {  // charged however flush() leaves (a write error throws)
    std::int64_t start;
    std::int64_t& total;
    ~CsvTimer() { total += std::chrono::steady_clock::now().time_since_epoch().count() - start; }
  } csv_timer{t1, csv_ns_};
  flush_topic<auv_msgs_VehicleState>(state_file_, states_);
  flush_topic<auv_msgs_ThrusterCommand>(command_file_, commands_);
  flush_topic<auv_msgs_ThrusterStatus>(thruster_file_, thruster_);
  flush_topic<auv_msgs_ControllerStatus>(controller_file_, controller_);
  // Fault events are kept by event_id: a row for each new event, and another when one changes.
  std::string b;
  for (const auto& [id, f] : faults_) {
    std::string row;
    append_row<auv_msgs_FaultCommand>(row, f);
    auto [it, added] = fault_rows_written_.try_emplace(id, row);
    if (!added && it->second == row) continue;
    it->second = row;
    b += row;
  }
  if (!b.empty()) append(fault_file_, b);
  flush_topic<auv_msgs_HealthStatus>(health_file_, health_);
}

void Recorder::flush() {
  flush_sinks();
  compact();
}

void Recorder::compact() {
  const bool mcap = mcap_.is_open();
  if (!mcap && !streaming_) return;  // no sink yet: a later one gets everything
  // What every open sink has: the smaller of the recording's count and the topic file's.
  const auto drop = [&](auto& samples, std::size_t& recorded, Stream& file) {
    std::size_t n = samples.size();
    if (mcap) n = std::min(n, recorded);
    if (streaming_) n = std::min(n, file.written);
    samples.erase(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(n));
    if (mcap) recorded -= n;
    if (streaming_) file.written -= n;
    return n;
  };
  drop(states_, recorded_.states, state_file_);
  drop(commands_, recorded_.commands, command_file_);
  drop(thruster_, recorded_.thruster, thruster_file_);
  drop(controller_, recorded_.controller, controller_file_);
  const std::size_t n = drop(health_, recorded_.health, health_file_);
  health_time_.erase(health_time_.begin(), health_time_.begin() + static_cast<std::ptrdiff_t>(n));
}

std::size_t Recorder::held() const {
  return states_.size() + commands_.size() + thruster_.size() + controller_.size() + health_.size();
}

std::string Recorder::summary() const {
  return fmt::format("{} states, {} commands, {} thruster status, {} controller status, {} fault events, {} health",
                     received_.states, received_.commands, received_.thruster, received_.controller, faults_.size(),
                     received_.health);
}

}  // namespace auv::monitor
