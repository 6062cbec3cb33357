# Tests mirror the modules: core (math), io (config, run folder, auv-sim CLI), scenario (closed-loop
# runs), dds (the C++ layer across processes), stack (the four processes), report (auv-report).
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(report)
if(TARGET auv_dds)
  add_subdirectory(dds)
  add_subdirectory(monitor)
  add_subdirectory(stack)
endif()
