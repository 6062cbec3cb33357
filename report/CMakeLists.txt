# auv-report: figures (Figures 4-11 of the paper) and report.md for run folders
# (docs/run-folder.md). The implementation is report/auv_report.py; CMake only generates a thin
# bash wrapper that execs Debian's Python 3 (which has matplotlib and numpy) on it.
include(GNUInstallDirs)

set(AUV_REPORT_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python 3 interpreter with matplotlib and numpy, used by auv-report")

# Build tree: ${CMAKE_BINARY_DIR}/bin/auv-report runs the script from the source tree.
set(AUV_REPORT_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/auv_report.py)
configure_file(auv-report.in ${CMAKE_BINARY_DIR}/bin/auv-report @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                   WORLD_READ WORLD_EXECUTE)

# Install tree: the script goes to libexec/auv_ftc, the wrapper finds it relative to itself.
set(AUV_REPORT_SCRIPT
    "$(dirname \"$(readlink -f \"$0\")\")/../${CMAKE_INSTALL_LIBEXECDIR}/auv_ftc/auv_report.py")
configure_file(auv-report.in ${CMAKE_CURRENT_BINARY_DIR}/install/auv-report @ONLY)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/install/auv-report
        DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES auv_report.py DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/auv_ftc)
