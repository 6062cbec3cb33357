# AUV_BUILD_FUZZ: every target of this build is instrumented for libFuzzer (coverage) and built
# with AddressSanitizer + UBSan; only the fuzz targets link libFuzzer's main (fuzz/CMakeLists.txt).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AUV_BUILD_FUZZ needs clang for C and C++ (libFuzzer), got ${CMAKE_C_COMPILER_ID}/"
                      "${CMAKE_CXX_COMPILER_ID}: configure a separate build dir with -DCMAKE_C_COMPILER=clang-14 "
                      "-DCMAKE_CXX_COMPILER=clang++-14, or run fuzz/run.sh")
endif()
# -fno-sanitize-recover: a UBSan finding aborts, so libFuzzer records it as a crash.
set(AUV_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
add_compile_options(-fsanitize=fuzzer-no-link ${AUV_FUZZ_SANITIZERS})
add_link_options(${AUV_FUZZ_SANITIZERS})
