#pragma once
/// Umbrella header of the auv::dds layer.
#include "auv/dds/entity.hpp"
#include "auv/dds/listener.hpp"
#include "auv/dds/msg_traits.hpp"
#include "auv/dds/participant.hpp"
#include "auv/dds/pubsub.hpp"
#include "auv/dds/qos.hpp"
#include "auv/dds/qos_profiles.hpp"
#include "auv/dds/reader.hpp"
#include "auv/dds/topic.hpp"
#include "auv/dds/waitset.hpp"
#include "auv/dds/writer.hpp"
