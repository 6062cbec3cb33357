#include "auv/node/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

#include "auv/node/runtime.hpp"

namespace auv::node {
namespace {

/// "Operation not permitted (EPERM)".
std::string errno_text(int e) {
  const char* name = strerrorname_np(e);
  return std::string(std::strerror(e)) + " (" + (name ? name : std::to_string(e).c_str()) + ")";
}

void append(std::string& list, const std::string& item) {
  if (!list.empty()) list += ", ";
  list += item;
}

}  // namespace

std::string RealtimeOutcome::warning() const {
  if (refused.empty()) return {};
  return "stack.realtime asked " + asked + ": " + refused + "; the control thread runs " + running + " instead" +
         (permission ? " (permissions: CAP_SYS_NICE or ulimit -r for SCHED_FIFO, CAP_IPC_LOCK or ulimit -l for mlockall)"
                     : "");
}

std::string dds_receive_config(const io::RealtimeParams& r) {
  if (r.policy != io::RealtimePolicy::kFifo || !r.dds_receive) return {};
  return "<CycloneDDS><Domain Id=\"any\"><Internal><MultipleReceiveThreads>false</MultipleReceiveThreads>"
         "</Internal><Threads><Thread name=\"recv\"><Scheduling><Class>realtime</Class><Priority>" +
         std::to_string(r.priority) + "</Priority></Scheduling></Thread></Threads></Domain></CycloneDDS>";
}

bool use_dds_receive_realtime(const io::RealtimeParams& r) {
  const std::string config = dds_receive_config(r);
  if (config.empty()) return false;
  // Cyclone creates the thread with an explicit SCHED_FIFO: ask for one the same way first.
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return false;
  sched_param sp{};
  sp.sched_priority = r.priority;
  pthread_t probe{};
  const bool granted = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED) == 0 &&
                       pthread_attr_setschedpolicy(&attr, SCHED_FIFO) == 0 &&
                       pthread_attr_setschedparam(&attr, &sp) == 0 &&
                       pthread_create(&probe, &attr, [](void*) -> void* { return nullptr; }, nullptr) == 0;
  pthread_attr_destroy(&attr);
  if (!granted) return false;
  pthread_join(probe, nullptr);
  append_dds_config(config);
  spdlog::info("DDS receive thread: SCHED_FIFO {} (one receive thread)", r.priority);
  return true;
}

void prepare_realtime(const io::RealtimeParams& r, const std::string& file) {
  io::validate(r, file);
  (void)use_dds_receive_realtime(r);
}

RealtimeOutcome apply_realtime(const io::RealtimeParams& r) {
  RealtimeOutcome o;
  std::string running;
  if (r.policy == io::RealtimePolicy::kFifo) {
    append(o.asked, "SCHED_FIFO " + std::to_string(r.priority));
    sched_param sp{};
    sp.sched_priority = r.priority;
    // pthread_setschedparam: this thread only (sched_setscheduler(0) would be the same on Linux,
    // but says less); DDS's threads, created with the participant, keep their own (use_dds_receive_realtime).
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    o.fifo = e == 0;
    if (e != 0) append(o.refused, "SCHED_FIFO refused: " + errno_text(e));
    o.permission = o.permission || e == EPERM;
  }
  append(running, o.fifo ? "SCHED_FIFO " + std::to_string(r.priority) : std::string("SCHED_OTHER"));
  if (r.lock_memory) {
    append(o.asked, "mlockall");
    o.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!o.memory_locked) {
      const int e = errno;
      append(o.refused, "mlockall refused: " + errno_text(e));
      o.permission = o.permission || e == EPERM || e == ENOMEM;  // ENOMEM: over RLIMIT_MEMLOCK
    }
  }
  append(running, o.memory_locked ? "memory locked" : "memory not locked");
  if (r.cpu >= 0) {
    append(o.asked, "CPU " + std::to_string(r.cpu));
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(r.cpu), &set);
    const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    o.pinned = e == 0;
    if (e != 0) append(o.refused, "CPU " + std::to_string(r.cpu) + " refused: " + errno_text(e));
  }
  append(running, o.pinned ? "on CPU " + std::to_string(r.cpu) : std::string("on any CPU"));
  o.running = running;
  if (!o.refused.empty())
    spdlog::warn("{}", o.warning());
  else if (!o.asked.empty())
    spdlog::info("control thread: {}", o.running);
  return o;
}

LockstepCpuOutcome share_lockstep_cpu(io::LockstepCpu how, int domain) {
  LockstepCpuOutcome o;
  if (how == io::LockstepCpu::kAny) return o;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) {
    const int e = errno;
    o.message = "stack.lockstep_cpu shared: the CPU mask is unreadable (" + errno_text(e) + "); running on any CPU";
    spdlog::warn("{}", o.message);
    return o;
  }
  const int n = CPU_COUNT(&set);
  if (n < 1) return o;
  const int pick = ((domain % n) + n) % n;  // the pick-th CPU of the mask, counting from 0
  int cpu = -1;
  for (int c = 0, seen = 0; c < CPU_SETSIZE && cpu < 0; ++c)
    if (CPU_ISSET(c, &set) && seen++ == pick) cpu = c;
  if (n > 1) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(static_cast<unsigned>(cpu), &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0) {
      const int e = errno;  // before any allocation below
      o.message = "stack.lockstep_cpu shared: CPU " + std::to_string(cpu) + " refused (" + errno_text(e) +
                  "); running on any CPU";
      spdlog::warn("{}", o.message);
      return o;
    }
  }
  o.cpu = cpu;
  o.message = "lockstep: every thread on CPU " + std::to_string(cpu) +
              ", shared with the other end of the lockstep pair (stack.lockstep_cpu shared; CPU " +
              std::to_string(pick + 1) + " of " + std::to_string(n) + " by domain " + std::to_string(domain) + ")";
  spdlog::info("{}", o.message);
  return o;
}

}  // namespace auv::node
