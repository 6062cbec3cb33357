# Tests mirror the modules: core (math), io (config, run folder, auv-sim CLI), scenario (closed-loop
# runs), dds (the C++ layer across processes), faults (timeline), monitor (recorder, health, tap), controller (the DDS-free loop and a
# restarted plant), stack (the four processes), deploy (launcher, tools, README lines), report,
# record (the MCAP writer and reader, a run's recording), live (the Foxglove server, auv-live, the dashboard).
add_subdirectory(core)
add_subdirectory(io)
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
  add_subdirectory(deploy)
  add_subdirectory(reliability)
  # DDS Security (label security) and two hosts in network namespaces (label multihost).
  foreach(_dir IN ITEMS security multihost)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
      add_subdirectory(${_dir})
    endif()
  endforeach()
endif()
