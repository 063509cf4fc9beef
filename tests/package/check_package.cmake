# ctest's package_consumer: installs the build tree into a fresh prefix (`cmake --install`),
# checks that the command, the data and the package files are where docs/ARCHITECTURE.md says,
# then configures, builds and runs tests/package/consumer against it with find_package(plavis).
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DLIBDIR=lib -DCXX=c++ \
#         [-DSANITIZE_FLAGS=-fsanitize=...] -P check_package.cmake
# A sanitized build's libraries need a consumer compiled and linked with the same sanitizers:
# under AddressSanitizer Eigen allocates with its own aligned malloc (it does not trust glibc's
# alignment there), and an inline destructor compiled without it would free with plain free.
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR LIBDIR CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_package.cmake: -D${var}=... is required")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(path bin/plavis libexec/plavis/plavis-suite ${LIBDIR}/cmake/plavis/plavisConfig.cmake
             ${LIBDIR}/cmake/plavis/plavisConfigVersion.cmake ${LIBDIR}/cmake/plavis/plavisTargets.cmake
             ${LIBDIR}/libplavis_analysis.a ${LIBDIR}/libplavis_core.a include/plavis/analysis/measures.h
             include/plavis/core/error.h include/plavis/experiment/server/server.h
             share/plavis/corpora/consonants-fr.tsv share/plavis/web/index.html)
  if(NOT EXISTS ${prefix}/${path})
    message(FATAL_ERROR "the installation has no ${path} (in ${prefix})")
  endif()
endforeach()
# The installed command runs from its own folder (it finds libexec/plavis/plavis-suite).
run(${prefix}/bin/plavis speaker --help)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer -B ${WORK_DIR}/consumer
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX}
    "-DCMAKE_CXX_FLAGS=${SANITIZE_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZE_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
run(${WORK_DIR}/consumer/consumer)
