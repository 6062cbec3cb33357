# Tests of the fault injector's timeline building (label: faults). No DDS is used, though the
# library links it.
add_executable(faults_tests test_timeline.cpp)
target_link_libraries(faults_tests PRIVATE auv_faults Catch2::Catch2 auv_warnings)
target_compile_definitions(faults_tests PRIVATE
  AUV_TEST_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios"
  AUV_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
auv_catch_discover_tests(faults_tests TEST_PREFIX "faults." PROPERTIES LABELS faults)
