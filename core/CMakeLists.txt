# auv_core: the middleware-free math (model, plant, controller, allocation, RBF, references,
# metrics). Eigen only: no DDS, no I/O, no allocation in a control or plant step.
add_library(auv_core STATIC
  src/allocation.cpp
  src/controller.cpp
  src/disturbance.cpp
  src/effectiveness_estimator.cpp
  src/faults.cpp
  src/kinematics.cpp
  src/limits.cpp
  src/metrics.cpp
  src/motion_fdi.cpp
  src/lag_compensator.cpp
  src/plant.cpp
  src/rbf.cpp
  src/reference.cpp
  src/rigid_body.cpp
  src/scenario.cpp
  src/simulation.cpp
  src/thruster_curve.cpp
  src/thruster_response.cpp
  src/thrusters.cpp
)
add_library(auv::core ALIAS auv_core)
target_include_directories(auv_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_core PUBLIC Eigen3::Eigen PRIVATE auv_warnings)
target_compile_features(auv_core PUBLIC cxx_std_17)
set_target_properties(auv_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
