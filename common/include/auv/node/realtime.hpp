#pragma once
/// stack.realtime applied to the calling thread: SCHED_FIFO, mlockall and CPU affinity, and to DDS's
/// receive thread (dds_receive) through Cyclone's own <Threads> configuration. DDS's other threads keep
/// the normal policy: a whole-process chrt measured worse (dds-notes.md). What the kernel refuses falls
/// back to the normal setting with ONE warning: what was asked, the errno, what runs instead.
#include <string>

#include "auv/io/config.hpp"

namespace auv::node {

/// What apply_realtime() obtained.
struct RealtimeOutcome {
  bool fifo = false;         ///< the thread runs SCHED_FIFO at the asked priority
  bool memory_locked = false;///< mlockall succeeded
  bool pinned = false;       ///< the thread is pinned to the asked CPU
  std::string asked;         ///< what was asked, in words ("SCHED_FIFO 80, mlockall, CPU 1")
  std::string refused;       ///< each refusal with its errno ("" when all was granted)
  std::string running;       ///< what runs now, in words
  bool permission = false;   ///< a refusal was for want of a permission (EPERM, ENOMEM of mlockall)
  /// The one warning line to log ("" when nothing was refused).
  std::string warning() const;
};

/// The Cyclone configuration that runs DDS's receive thread SCHED_FIFO at r.priority, for CYCLONEDDS_URI; "" unless
/// r asks fifo with dds_receive. Cyclone 0.10.2 configures only the thread named "recv", not the per-socket
/// "recvUC" it starts by default, so it asks for one receive thread (Internal/MultipleReceiveThreads false).
std::string dds_receive_config(const io::RealtimeParams& r);

/// Appends dds_receive_config(r) to CYCLONEDDS_URI when the kernel grants SCHED_FIFO at r.priority, probed on a
/// thread of its own (refused, Cyclone could not start the thread and the participant would fail; apply_realtime()
/// then warns once). Returns whether it did. Call before the first DDS entity.
bool use_dds_receive_realtime(const io::RealtimeParams& r);

/// What each process that takes stack.realtime does before its participant: validates `r` (ConfigError naming
/// `file`), then use_dds_receive_realtime(r).
void prepare_realtime(const io::RealtimeParams& r, const std::string& file);

/// Applies `r` to the calling thread (and mlockall to the process); logs one info line when
/// something was asked and granted, one warning when something was refused. Never throws.
RealtimeOutcome apply_realtime(const io::RealtimeParams& r);

/// What share_lockstep_cpu() did.
struct LockstepCpuOutcome {
  int cpu = -1;           ///< the CPU every thread started from now on runs on; -1: not pinned
  std::string message;    ///< the one line it logged
};

/// stack.lockstep_cpu applied to the calling thread before its participant, so that every thread Cyclone starts
/// inherits it: `shared` pins it to CPU number (domain mod n) of the n in its affinity mask. A plant and a
/// controller started alike on one domain pick the same one without a word between them, and stacks on other
/// domains (a sweep, the tests) spread over the others. A mask of one CPU is already shared, `any` leaves it.
/// Logs one line (info, or a warning when the kernel refuses); never throws.
LockstepCpuOutcome share_lockstep_cpu(io::LockstepCpu how, int domain);

}  // namespace auv::node
