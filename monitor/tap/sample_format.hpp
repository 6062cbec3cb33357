#pragma once
/// One human-readable line per sample (auv-tap echo). Raw wire values are shown as they arrived; a sample the
/// stack's from_msg would refuse gets " INVALID(<reason>)" appended, so a tap shows bad data instead of hiding it.
#include <string>

#include "auv_msgs.h"

namespace auv::tap {

/// "VehicleState vid=1 seq=12 t=0.120 eta=[...] nu=[...] age=0.21ms"
std::string format_sample(const auv_msgs_VehicleState& m);
/// "ThrusterCommand vid=1 seq=12 state_seq=12 mode=APISM status=OK u=[...] sat=[00000000]"
std::string format_sample(const auv_msgs_ThrusterCommand& m);
/// "ThrusterStatus vid=1 seq=12 t=0.120 failsafe=false cmd=[...] applied=[...] e=[...]"
std::string format_sample(const auv_msgs_ThrusterStatus& m);
/// "FaultCommand vid=1 event=1/2 thruster=1 kind=effectiveness value=0.83 start=20 ramp=0 duration=0 ..."
std::string format_sample(const auv_msgs_FaultCommand& m);
/// "ControllerStatus vid=1 seq=12 t=0.120 eta_err=[...] s=[...] beta_hat=... compute=...us ..."
std::string format_sample(const auv_msgs_ControllerStatus& m);
/// "HealthStatus vid=1 seq=3 controller=alive plant=alive faults=lost alarms=0x4[faults_lost] msg=\"...\" E=[...]"
std::string format_sample(const auv_msgs_HealthStatus& m);

}  // namespace auv::tap
