# Tests mirror the modules: core (math), io (config, run folder, auv-sim CLI), scenario (closed-loop
# runs), dds (the C++ layer across processes), faults (timeline), monitor (recorder, health, tap),
# controller (the DDS-free loop and a restarted plant), plant (the realtime plant's DDS-free
# schedule), stack (the four processes), deploy (launcher, tools, README lines), report, record (the
# MCAP writer and reader, a run's recording), live (the Foxglove server, auv-live, the dashboard).

# One test per case of a multi-process script: PREFIX_NAME runs
# `bash SCRIPT NAME BIN_DIR REPO DOMAIN WORK_DIR`. Each case is "NAME DOMAIN TIMEOUT_S"; SERIAL runs
# each alone (realtime cases measure wall time), SKIP77 makes exit 77 a skip (never a pass).
function(auv_add_script_cases prefix script label)
  cmake_parse_arguments(_a "SERIAL;SKIP77" "" "CASES" ${ARGN})
  foreach(_case IN LISTS _a_CASES)
    separate_arguments(_parts UNIX_COMMAND "${_case}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _domain)
    list(GET _parts 2 _timeout)
    set(_test ${prefix}_${_name})
    add_test(NAME ${_test}
             COMMAND bash ${script} ${_name} ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${_domain}
                     ${CMAKE_CURRENT_BINARY_DIR}/work_${_name})
    set_tests_properties(${_test} PROPERTIES LABELS ${label} TIMEOUT ${_timeout})
    if(_a_SERIAL)
      set_tests_properties(${_test} PROPERTIES RUN_SERIAL TRUE)
    endif()
    if(_a_SKIP77)
      set_tests_properties(${_test} PROPERTIES SKIP_RETURN_CODE 77)
    endif()
  endforeach()
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(record)
add_subdirectory(report)
add_subdirectory(bridge)
add_subdirectory(live)
add_subdirectory(fuzz)
if(TARGET auv_dds)
  add_subdirectory(dds)
  add_subdirectory(faults)
  add_subdirectory(monitor)
  add_subdirectory(stack)
  add_subdirectory(controller)
  add_subdirectory(plant)
  add_subdirectory(deploy)
  add_subdirectory(reliability)
  add_subdirectory(fleet)
  # DDS Security (label security) and two hosts in network namespaces (label multihost).
  foreach(_dir IN ITEMS security multihost)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
      add_subdirectory(${_dir})
    endif()
  endforeach()
endif()
