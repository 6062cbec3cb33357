#include "recorder.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "auv/core/controller.hpp"

namespace auv::monitor {
namespace {

template <typename V>
void put(std::string& b, const V& v, int n) {
  for (int i = 0; i < n; ++i) io::append_csv_number(b, v(i));
}

std::string names(const char* prefix, int n) {
  std::string s;
  for (int i = 1; i <= n; ++i) s += fmt::format(",{}{}", prefix, i);
  return s;
}

}  // namespace

std::int64_t time_key(double t) { return std::llround(t * 1e6); }

void Recorder::add(const dds::StateSample& s) { states_.push_back(s); }
void Recorder::add(const dds::CommandSample& s) { commands_.push_back(s); }
void Recorder::add(const dds::ThrusterStatusSample& s) { thruster_.push_back(s); }
void Recorder::add(const dds::ControllerStatusSample& s) { controller_.push_back(s); }
void Recorder::add(const dds::FaultSample& s) { faults_[s.event_id] = s; }
void Recorder::add(const dds::HealthSample& s) { health_.push_back(s); }

FaultSchedule Recorder::fault_schedule() const {
  FaultSchedule f;
  for (const auto& [id, s] : faults_) f.add(s.event);
  return f;
}

std::vector<io::TimeseriesRow> Recorder::rows(const ReferenceParams& reference, std::size_t* incomplete) const {
  std::map<std::int64_t, const dds::StateSample*> state_at;
  for (const auto& s : states_) state_at[time_key(s.state.t)] = &s;
  std::map<std::int64_t, const dds::ThrusterStatusSample*> thr_at;
  for (const auto& s : thruster_) thr_at[time_key(s.sim_time)] = &s;
  // The last controller step per instant wins (realtime may answer one state twice; lockstep never).
  std::map<std::int64_t, const dds::ControllerStatusSample*> ctl_at;
  for (const auto& s : controller_)
    if (!s.timing.zero_thrust_failsafe) ctl_at[time_key(s.sim_time)] = &s;
  std::vector<io::TimeseriesRow> out;
  out.reserve(ctl_at.size());
  std::size_t missing = 0;
  for (const auto& [key, cs] : ctl_at) {
    const auto st = state_at.find(key);
    const auto th = thr_at.find(key);
    if (st == state_at.end() || th == thr_at.end()) {
      ++missing;
      continue;
    }
    io::TimeseriesRow r;
    r.t = st->second->state.t;
    r.eta = st->second->state.eta;
    r.eta_d = sample_reference(reference, r.t).eta;
    r.eta_err = cs->eta_err;
    r.nu = st->second->state.nu;
    r.nu_err = cs->nu_err;
    r.cmd = th->second->commanded;
    r.applied = th->second->applied;
    r.effectiveness = th->second->effectiveness;
    r.beta_hat = cs->beta_hat;
    out.push_back(r);
  }
  if (incomplete) *incomplete = missing;
  return out;
}

void Recorder::write_topics(const std::string& dir) const {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  {
    std::string b = "vehicle_id,seq,stamp_ns,t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n";
    for (const auto& s : states_) {
      b += fmt::format("{},{},{}", s.vehicle_id, s.seq, s.stamp_ns);
      io::append_csv_number(b, s.state.t);
      put(b, s.state.eta, 6);
      put(b, s.state.nu, 6);
      b += '\n';
    }
    io::write_text_file(path("vehicle_state.csv"), b);
  }
  {
    std::string b = "vehicle_id,seq,state_seq,mode,status" + names("u", 8) + names("saturated", 8) + "\n";
    for (const auto& s : commands_) {
      b += fmt::format("{},{},{},{},{}", s.vehicle_id, s.seq, s.state_seq, to_string(s.mode), static_cast<int>(s.status));
      put(b, s.u, 8);
      for (bool f : s.saturated) b += f ? ",1" : ",0";
      b += '\n';
    }
    io::write_text_file(path("thruster_command.csv"), b);
  }
  {
    std::string b = "vehicle_id,seq,t,failsafe" + names("commanded", 8) + names("applied", 8) + names("e", 8) + "\n";
    for (const auto& s : thruster_) {
      b += fmt::format("{},{}", s.vehicle_id, s.seq);
      io::append_csv_number(b, s.sim_time);
      b += s.failsafe ? ",1" : ",0";
      put(b, s.commanded, 8);
      put(b, s.applied, 8);
      put(b, s.effectiveness, 8);
      b += '\n';
    }
    io::write_text_file(path("thruster_status.csv"), b);
  }
  {
    std::string b = "vehicle_id,seq,t" + names("eta_err", 6) + names("nu_err", 6) + names("s", 6) + ",beta_hat" +
                    names("tau_model", 6) + names("tau_pi", 6) + names("tau_switch", 6) + names("tau_nn", 6) +
                    names("tau_reach", 6) +
                    ",compute_time_ns,period_mean_ns,period_max_ns,period_jitter_ns,deadline_misses,stale_rejected,"
                    "nonfinite_rejected,zero_thrust_failsafe\n";
    for (const auto& s : controller_) {
      b += fmt::format("{},{}", s.vehicle_id, s.seq);
      io::append_csv_number(b, s.sim_time);
      put(b, s.eta_err, 6);
      put(b, s.nu_err, 6);
      put(b, s.s, 6);
      io::append_csv_number(b, s.beta_hat);
      for (const Vec6* v : {&s.tau_model, &s.tau_pi, &s.tau_switch, &s.tau_nn, &s.tau_reach}) put(b, *v, 6);
      const auto& t = s.timing;
      b += fmt::format(",{},{},{},{},{},{},{},{}\n", t.compute_time_ns, t.period_mean_ns, t.period_max_ns,
                       t.period_jitter_ns, t.deadline_misses, t.stale_rejected, t.nonfinite_rejected,
                       t.zero_thrust_failsafe ? 1 : 0);
    }
    io::write_text_file(path("controller_status.csv"), b);
  }
  {
    std::string b = "vehicle_id,event_id,timeline_size,thruster,kind,value,start_s,ramp_s,duration_s,period_s,announced\n";
    for (const auto& [id, s] : faults_) {
      const FaultEvent& e = s.event;
      b += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", s.vehicle_id, s.event_id, s.timeline_size, e.thruster,
                       to_string(e.kind), e.value, e.start_s, e.ramp_s, e.duration_s, e.period_s, e.announced ? 1 : 0);
    }
    io::write_text_file(path("fault_command.csv"), b);
  }
  {
    std::string b = "vehicle_id,seq,stamp_ns,controller_alive,plant_alive,faults_alive,deadline_misses,alarms,message" +
                    names("e_hat", 8) + "\n";
    for (const auto& s : health_) {
      std::string msg = s.message;
      for (char& c : msg)
        if (c == ',' || c == '\n') c = ';';
      b += fmt::format("{},{},{},{},{},{},{},{},{}", s.vehicle_id, s.seq, s.stamp_ns, s.controller_alive ? 1 : 0,
                       s.plant_alive ? 1 : 0, s.faults_alive ? 1 : 0, s.deadline_misses, s.alarms, msg);
      if (s.effectiveness_estimate) put(b, *s.effectiveness_estimate, 8);
      else b += ",,,,,,,,";  // no estimate yet: empty, never a made-up 1
      b += '\n';
    }
    io::write_text_file(path("health_status.csv"), b);
  }
}

std::string Recorder::summary() const {
  return fmt::format("{} states, {} commands, {} thruster status, {} controller status, {} fault events, {} health",
                     states_.size(), commands_.size(), thruster_.size(), controller_.size(), faults_.size(),
                     health_.size());
}

}  // namespace auv::monitor
