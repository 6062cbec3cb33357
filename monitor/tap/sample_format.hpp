#pragma once
/// One human-readable line per sample (auv-tap echo): "<Type> label=value …" in IDL order, from the type's
/// description (auv/dds/msg_fields.hpp). Raw wire values are shown as they arrived; a sample the stack's
/// from_msg would refuse gets " INVALID(<reason>)" appended, so a tap shows bad data instead of hiding it.
#include <string>

#include "auv_msgs.h"

namespace auv::tap {

/// One line per sample; see above.
std::string format_sample(const auv_msgs_VehicleState& m);
std::string format_sample(const auv_msgs_ThrusterCommand& m);
std::string format_sample(const auv_msgs_ThrusterStatus& m);
std::string format_sample(const auv_msgs_FaultCommand& m);
std::string format_sample(const auv_msgs_ControllerStatus& m);
std::string format_sample(const auv_msgs_HealthStatus& m);

}  // namespace auv::tap
