# auv_record: the MCAP writer and reader (https://mcap.dev/spec, format version 0). libzstd and zlib (its
# CRC-32) only: no DDS, no JSON library, no logging (errors throw std::runtime_error naming the file).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
add_library(auv_record STATIC src/crc32.cpp src/mcap_writer.cpp src/mcap_reader.cpp)
add_library(auv::record ALIAS auv_record)
target_include_directories(auv_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_record PRIVATE PkgConfig::ZSTD ZLIB::ZLIB Threads::Threads auv_warnings)

# auv_run_recording: a run's topics in run.mcap (one JSON channel per IDL type, from its description).
# It needs the IDL's generated header (the struct layouts), not the DDS runtime.
if(AUV_BUILD_DDS)
  add_library(auv_run_recording STATIC src/run_recording.cpp src/run_reading.cpp)
  target_link_libraries(auv_run_recording PUBLIC auv_record auv_msg_desc auv_io PRIVATE auv_warnings)
endif()
