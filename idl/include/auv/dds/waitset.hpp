#pragma once
/// WaitSet, ReadCondition and GuardCondition (ISO C++: dds::core::cond::*).
#include <chrono>
#include <cstddef>
#include <vector>

#include "auv/dds/reader.hpp"

namespace auv::dds {

/// A condition on a reader's sample/view/instance states (e.g. DDS_NOT_READ_SAMPLE_STATE).
class ReadCondition : public Entity {
 public:
  /// Creates the condition on reader with a state mask (DDS_ANY_STATE: any sample present).
  template <class T>
  explicit ReadCondition(const DataReader<T>& reader, std::uint32_t mask = DDS_ANY_STATE)
      : Entity(check(dds_create_readcondition(reader.handle(), mask), "dds_create_readcondition")) {}
};

/// A condition the application triggers itself (e.g. to wake a waiting loop for shutdown).
class GuardCondition : public Entity {
 public:
  /// Creates an untriggered guard condition in participant.
  explicit GuardCondition(const DomainParticipant& participant);
  /// Sets or clears the trigger.
  void set(bool triggered);
  /// Reads and clears the trigger.
  bool take();
};

/// Blocks until an attached condition triggers. A reader or writer attached directly acts as its
/// status condition: enable the statuses with set_status_mask (or attach_status) first.
class WaitSet : public Entity {
 public:
  /// Creates the waitset in participant.
  explicit WaitSet(const DomainParticipant& participant);
  /// Attaches a reader/writer (status condition), ReadCondition or GuardCondition; token is what wait() reports.
  void attach(const Entity& condition, dds_attach_t token);
  /// Sets entity's status mask to mask, then attaches it (e.g. DDS_DATA_AVAILABLE_STATUS on a reader).
  void attach_status(Entity& entity, std::uint32_t mask, dds_attach_t token);
  /// Detaches a condition.
  void detach(const Entity& condition);
  /// Waits up to timeout; the tokens of the triggered conditions, empty on timeout. Throws on a DDS error.
  std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout);
  /// Allocation-free wait: fills up to capacity tokens, returns how many triggered (0 on timeout, < 0 on error).
  dds_return_t wait(dds_attach_t* tokens, std::size_t capacity, std::chrono::nanoseconds timeout) noexcept;

 private:
  std::size_t attached_ = 0;
};

}  // namespace auv::dds
