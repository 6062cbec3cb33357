#pragma once
/// stack.realtime applied to the calling thread: SCHED_FIFO (this thread only: DDS's own threads,
/// made before, keep the normal policy, which measured better than a whole-process chrt, see
/// /work/shared/docs/dds-notes.md), mlockall and CPU affinity. What the kernel refuses falls back
/// to the normal setting with ONE warning: what was asked, the errno, what runs instead.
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

/// Applies `r` to the calling thread (and mlockall to the process); logs one info line when
/// something was asked and granted, one warning when something was refused. Never throws.
RealtimeOutcome apply_realtime(const io::RealtimeParams& r);

}  // namespace auv::node
