#pragma once
/// TopicTraits for the generated auv_msgs types, so Topic<auv_msgs_X>, DataWriter<..>, DataReader<..> are typed.
#include "auv/dds/topic.hpp"
#include "auv_msgs.h"

namespace auv::dds {

#define AUV_DDS_TOPIC_TRAITS(Type)                                                     \
  template <>                                                                          \
  struct TopicTraits<Type> {                                                           \
    /** The idlc-generated descriptor. */                                              \
    static const dds_topic_descriptor_t* descriptor() noexcept { return &Type##_desc; } \
  };

AUV_DDS_TOPIC_TRAITS(auv_msgs_VehicleState)
AUV_DDS_TOPIC_TRAITS(auv_msgs_ThrusterCommand)
AUV_DDS_TOPIC_TRAITS(auv_msgs_ThrusterStatus)
AUV_DDS_TOPIC_TRAITS(auv_msgs_FaultCommand)
AUV_DDS_TOPIC_TRAITS(auv_msgs_ControllerStatus)
AUV_DDS_TOPIC_TRAITS(auv_msgs_HealthStatus)
AUV_DDS_TOPIC_TRAITS(auv_msgs_BridgeRequest)

#undef AUV_DDS_TOPIC_TRAITS

}  // namespace auv::dds
