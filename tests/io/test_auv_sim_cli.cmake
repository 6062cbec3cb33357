# The auv-sim command line (ctest test_auv_sim_cli, label io):
#   cmake -DAUV_SIM=<auv-sim> -DWORK_DIR=<scratch dir> -P test_auv_sim_cli.cmake
if(NOT AUV_SIM OR NOT WORK_DIR)
  message(FATAL_ERROR "usage: cmake -DAUV_SIM=... -DWORK_DIR=... -P test_auv_sim_cli.cmake")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(failures 0)
# check(MESSAGE CONDITION...): the condition is passed as separate arguments (an if() expression).
macro(check msg)
  if(${ARGN})
    message(STATUS "ok: ${msg}")
  else()
    message(SEND_ERROR "FAILED: ${msg}")
    math(EXPR failures "${failures} + 1")
  endif()
endmacro()

# 1. --help exits 0 and lists the subcommands.
execute_process(COMMAND "${AUV_SIM}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("--help exits 0 (got ${rc})" rc EQUAL 0)
string(FIND "${out}" "replay" pos)
check("--help mentions replay" NOT pos EQUAL -1)

# 2. A bad configuration: exit 2, the key named on stderr, no run folder written.
file(WRITE "${WORK_DIR}/bad.yaml" "scenario: bad\ncontroller:\n  k9: [1, 1, 1, 3, 3, 3]\n")
execute_process(COMMAND "${AUV_SIM}" run --scenario "${WORK_DIR}/bad.yaml" --out "${WORK_DIR}/bad_run" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("a bad config exits with status 2 (got ${rc})" rc EQUAL 2)
string(FIND "${err}" "controller.k9" pos)
check("stderr names the bad key controller.k9 (stderr: '${err}', stdout: '${out}')" NOT pos EQUAL -1)
check("no run folder is written for a bad config" NOT EXISTS ${WORK_DIR}/bad_run)

# 2b. A bad command-line override is a configuration error too.
execute_process(COMMAND "${AUV_SIM}" run --scenario no_such_scenario --out "${WORK_DIR}/none" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("an unknown scenario exits with status 2 (got ${rc})" rc EQUAL 2)
check("no run folder for an unknown scenario" NOT EXISTS ${WORK_DIR}/none)

# 3. A short fault1 run writes the run folder.
execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 25 --out "${WORK_DIR}/run" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("run --scenario fault1 --duration 25 exits 0 (got ${rc}: ${err})" rc EQUAL 0)
foreach(f config.yaml timeseries.csv metrics.json)
  check("the run folder holds ${f}" EXISTS ${WORK_DIR}/run/${f})
endforeach()
if(EXISTS "${WORK_DIR}/run/timeseries.csv")
  file(STRINGS "${WORK_DIR}/run/timeseries.csv" rows)
  list(LENGTH rows n)
  check("timeseries.csv has a header and 2501 rows for 25 s at 100 Hz (got ${n} lines)" n EQUAL 2502)
endif()
if(EXISTS "${WORK_DIR}/run/metrics.json")
  file(READ "${WORK_DIR}/run/metrics.json" json)
  string(JSON scen ERROR_VARIABLE jerr GET "${json}" scenario)
  check("metrics.json is valid JSON naming the scenario (${jerr})" scen STREQUAL fault1)
  string(JSON onset ERROR_VARIABLE jerr GET "${json}" fault_onset_s)
  check("metrics.json: fault_onset_s = 20 (got ${onset})" onset EQUAL 20)
  foreach(k settle_time_s hold_until_s recovery_time_s max_abs_eta_error_after_recovery
            max_abs_nu_error_after_recovery rms_position_error_m rms_attitude_error_rad saturation_fraction
            chatter_sign_changes_per_s beta_hat_end)
    string(JSON t ERROR_VARIABLE jerr TYPE "${json}" ${k})
    check("metrics.json has ${k}" NOT jerr)
  endforeach()
endif()
if(EXISTS "${WORK_DIR}/run/config.yaml")
  file(READ "${WORK_DIR}/run/config.yaml" cfg)
  string(FIND "${cfg}" "duration_s: 25" pos)
  check("config.yaml records the overridden duration" NOT pos EQUAL -1)
endif()

# 4. replay: a 0.5 s thrust table gives the header and 501 rows, one per plant step from t = 0.
file(WRITE "${WORK_DIR}/thrust.csv" "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,0,0,0,0,10,10,10,10\n0.5,0,0,0,0,0,0,0,0\n")
execute_process(COMMAND "${AUV_SIM}" replay --thrust "${WORK_DIR}/thrust.csv" --out "${WORK_DIR}/replay.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("replay exits 0 (got ${rc}: ${err})" rc EQUAL 0)
if(EXISTS "${WORK_DIR}/replay.csv")
  file(STRINGS "${WORK_DIR}/replay.csv" rows)
  list(LENGTH rows n)
  check("replay.csv has a header and 501 rows (got ${n} lines)" n EQUAL 502)
  list(GET rows 0 header)
  check("replay header (got '${header}')" header STREQUAL t,x,y,z,phi,theta,psi,u,v,w,p,q,r)
  list(GET rows 1 first)
  string(REPLACE "," ";" first "${first}")
  list(GET first 0 t0)
  check("the first replay row is t = 0 (got ${t0})" t0 EQUAL 0)
  list(GET rows 501 last)
  string(REPLACE "," ";" last "${last}")
  list(GET last 0 t1)
  check("the last replay row is t = 0.5 (got ${t1})" t1 STREQUAL 0.5)
else()
  check("replay.csv written" FALSE)
endif()

if(failures GREATER 0)
  message(FATAL_ERROR "${failures} auv-sim CLI check(s) failed")
endif()
