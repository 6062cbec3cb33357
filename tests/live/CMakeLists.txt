# Tests of auv_live (label: live): the protocol pieces (SHA-1, base64, frames, JSON, HTTP paths), the
# server over raw sockets in-process, and the server against the reference Foxglove client
# (@foxglove/ws-protocol, tests/live/peer/).
add_executable(live_tests test_main.cpp test_protocol.cpp test_server.cpp)
target_include_directories(live_tests PRIVATE ${PROJECT_SOURCE_DIR}/live/src)
target_link_libraries(live_tests PRIVATE auv_live auv_io auv_warnings Catch2::Catch2)
target_compile_definitions(live_tests PRIVATE AUV_TEST_LIVE_WWW="${CMAKE_CURRENT_SOURCE_DIR}/www")
auv_catch_discover_tests(live_tests PROPERTIES LABELS live)

# The reference client: live_test_server (three channels, a static folder) against
# @foxglove/ws-protocol 0.8.0 + ws 8.23.2 (tests/live/peer/). Skipped (77) without node/npm.
add_executable(live_test_server live_test_server.cpp)
target_link_libraries(live_test_server PRIVATE auv_live auv_io auv_warnings CLI11::CLI11 spdlog::spdlog)
add_test(NAME live_foxglove_peer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_peer.sh $<TARGET_FILE:live_test_server>
                 ${CMAKE_CURRENT_SOURCE_DIR}/www ${CMAKE_CURRENT_BINARY_DIR}/peer_work)
set_tests_properties(live_foxglove_peer PROPERTIES LABELS live TIMEOUT 400 SKIP_RETURN_CODE 77)

# The built-in dashboard in headless Chromium (label: browser), against a stand-in server.
add_subdirectory(browser)

# auv-live in front of real lockstep stacks (DDS domains 193, 194): the reference client (label live)
# and the dashboard in Chromium (label browser) each request a fault that must reach the plant.
if(TARGET auv-live)
  foreach(v IN ITEMS client browser)
    if(v STREQUAL client)
      set(name live_stack)
      set(label live)
      set(domain 193)
    else()
      set(name live_dashboard_stack)
      set(label browser)
      set(domain 194)
    endif()
    add_test(NAME ${name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_stack.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/work_${name}
                     ${domain} ${v})
    # They may run beside each other: two lockstep stacks and Chromium on two cores once starved the
    # monitor past its writers' keep-last history (174 of 200 001 commands lost); lockstep writers now
    # wait for the recorder instead (dds::recorded_writer_qos), and both passed side by side so.
    set_tests_properties(${name} PROPERTIES LABELS "${label}" TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
  # The same client case under DDS Security (both stacks and auv-live secured; label security).
  add_test(NAME live_secured
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_stack.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/work_live_secured
                   195 secure)
  # Alone: beside live_stack and live_dashboard_stack (three stacks and Chromium on two cores) the
  # monitor, at nice 10, fell more than its writers' 4096-sample history behind in a lockstep run
  # and live_stack's recording missed 721 of 200 001 states.
  set_tests_properties(live_secured PROPERTIES LABELS "security;live" TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # auv-live as one vehicle of a two-vehicle realtime fleet: it sees and faults that vehicle only. Every
  # domain is taken: it shares 195 with live_secured and security_forged_commands, all run alone (RUN_SERIAL).
  add_test(NAME live_fleet
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live_fleet.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/work_live_fleet 195)
  set_tests_properties(live_fleet PROPERTIES LABELS "live;fleet" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()
