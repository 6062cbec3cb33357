#include "auv/node/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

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

RealtimeOutcome apply_realtime(const io::RealtimeParams& r) {
  RealtimeOutcome o;
  std::string running;
  if (r.policy == io::RealtimePolicy::kFifo) {
    append(o.asked, "SCHED_FIFO " + std::to_string(r.priority));
    sched_param sp{};
    sp.sched_priority = r.priority;
    // pthread_setschedparam: this thread only (sched_setscheduler(0) would be the same on Linux,
    // but says less); DDS's threads, created with the participant, keep SCHED_OTHER.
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

}  // namespace auv::node
