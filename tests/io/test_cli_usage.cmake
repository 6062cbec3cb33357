# Usage errors in every executable (ctest test_cli_usage, label io): a non-finite, infinite or
# negative number, an unknown option and a missing required option each exit 2 with exactly one
# line on stderr. Parse errors come before any DDS call, so no DDS is touched.
#   cmake -DBIN_DIR=<dir of the executables> -DWORK_DIR=<scratch dir> -P test_cli_usage.cmake
# Executables that are not built (no DDS) are reported and skipped.
if(NOT BIN_DIR OR NOT WORK_DIR)
  message(FATAL_ERROR "usage: cmake -DBIN_DIR=... -DWORK_DIR=... -P test_cli_usage.cmake")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(failures 0)
set(cases 0)

# usage_error(PROGRAM ARGS...): PROGRAM ARGS exits 2 and writes one line to stderr.
function(usage_error program)
  set(exe "${BIN_DIR}/${program}")
  if(NOT EXISTS "${exe}")
    return()
  endif()
  execute_process(COMMAND "${exe}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 20
                  WORKING_DIRECTORY "${WORK_DIR}")
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  string(REPLACE ";" " " args "${ARGN}")
  if(rc STREQUAL "2" AND lines EQUAL 1 AND err MATCHES "\n$")
    string(STRIP "${err}" line)
    message(STATUS "ok: ${program} ${args} -> 2: ${line}")
  else()
    message(SEND_ERROR "FAILED: ${program} ${args}: exit ${rc} (want 2), ${lines} stderr lines (want 1):\n${err}")
    math(EXPR failures "${failures} + 1")
    set(failures ${failures} PARENT_SCOPE)
  endif()
  math(EXPR cases "${cases} + 1")
  set(cases ${cases} PARENT_SCOPE)
endfunction()

# A number option of each program: NaN, Inf and -1 (its ranges are all positive), then an
# unknown option and, where the program has one, a missing required option.
macro(bad_numbers program option)
  foreach(v nan inf -1)
    usage_error(${program} ${ARGN} ${option} ${v})
  endforeach()
endmacro()

set(out --out "${WORK_DIR}/never")
bad_numbers(auv-sim --duration run ${out})
usage_error(auv-sim run ${out} --rate nan)
usage_error(auv-sim run ${out} --rate inf)
usage_error(auv-sim run ${out} --bogus)
usage_error(auv-sim run)                                   # --out is required
usage_error(auv-sim)                                       # a subcommand is required
usage_error(auv-sim check --duration nan)
usage_error(auv-sim replay --out "${WORK_DIR}/r.csv")      # --thrust is required
usage_error(auv-sim replay --thrust "${CMAKE_CURRENT_LIST_FILE}" --out "${WORK_DIR}/r.csv" --max-duration nan)

bad_numbers(auv-controller --rate)
usage_error(auv-controller --domain nan)
usage_error(auv-controller --bogus)

bad_numbers(auv-plant --duration)
usage_error(auv-plant --startup-timeout nan)
usage_error(auv-plant --bogus)

bad_numbers(auv-monitor --domain ${out})
usage_error(auv-monitor ${out} --bogus)
usage_error(auv-monitor)                                   # --out is required

bad_numbers(auv-faults --exit-after --dry-run)
usage_error(auv-faults --dry-run --wait-timeout nan)
usage_error(auv-faults --thruster 3 --effectiveness 0.5 --at nan --dry-run)
usage_error(auv-faults --bogus)

bad_numbers(auv-tap --duration list)
usage_error(auv-tap hz state --window nan)
usage_error(auv-tap echo state --duration inf)
usage_error(auv-tap list --bogus)
usage_error(auv-tap echo)                                  # the topic is required

foreach(program auv-sim auv-controller auv-plant auv-monitor auv-faults auv-tap)
  if(NOT EXISTS "${BIN_DIR}/${program}")
    message(STATUS "skipped: ${program} is not built")
  endif()
endforeach()
foreach(f never r.csv)
  if(EXISTS "${WORK_DIR}/${f}")
    message(SEND_ERROR "FAILED: a refused command line wrote ${f}")
    math(EXPR failures "${failures} + 1")
  endif()
endforeach()
message(STATUS "${cases} usage errors checked")
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} usage error check(s) failed")
endif()
