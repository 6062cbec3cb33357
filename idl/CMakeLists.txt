# idl/: the topic types (auv_msgs, generated C) and the auv::dds C++ layer (auv_dds).

# idlc makes an INTERFACE library whose .c would be compiled into every consumer: compile it once here.
idlc_generate(TARGET auv_msgs_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/auv_msgs.idl)
add_library(auv_msgs STATIC)
target_link_libraries(auv_msgs PRIVATE auv_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(auv_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(auv_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C)
add_library(auv::msgs ALIAS auv_msgs)

add_library(auv_dds STATIC
  src/entity.cpp
  src/listener.cpp
  src/qos_profiles.cpp
  src/conversion.cpp
)
add_library(auv::dds ALIAS auv_dds)
target_include_directories(auv_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# auv_node: take_valid.hpp rate-limits its warning with node::RateLimiter.
target_link_libraries(auv_dds PUBLIC auv_msgs CycloneDDS::ddsc auv::core auv_node spdlog::spdlog PRIVATE auv_warnings)
target_compile_features(auv_dds PUBLIC cxx_std_17)
set_target_properties(auv_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)

# auv_msg_desc: the one description of every IDL type (msg_fields.hpp, msg_json.hpp) for code that
# reads or writes samples without DDS (the recording, auv-sim): the generated struct layouts only.
add_library(auv_msg_desc INTERFACE)
add_dependencies(auv_msg_desc auv_msgs)
target_include_directories(auv_msg_desc INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}
                           $<TARGET_PROPERTY:CycloneDDS::ddsc,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(auv_msg_desc INTERFACE auv::core auv_io)
