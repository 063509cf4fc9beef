# The installed package (`cmake --install BUILD --prefix PREFIX`, docs/ARCHITECTURE.md
# "Installation"):
#   bin/plavis, libexec/plavis/plavis-suite       the command (cli/CMakeLists.txt)
#   lib/libplavis_<module>.a                      every library, as plavis::<module>
#   include/plavis/<folder>/*.h                   their headers (cmake/PlavisHelpers.cmake)
#   lib/cmake/plavis/plavisConfig.cmake, ...      find_package(plavis) for other projects
#   share/plavis/corpora, share/plavis/web        the data the command embeds, to read and adapt
# tests/package builds a small project against it in ctest (package_consumer).
include(CMakePackageConfigHelpers)
set(PLAVIS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/plavis)
if(PLAVIS_ANALYSIS_ONLY)
  set(PLAVIS_PACKAGE_PART ANALYSIS)
else()
  set(PLAVIS_PACKAGE_PART SUITE)
endif()
install(EXPORT plavisTargets NAMESPACE plavis:: DESTINATION ${PLAVIS_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/plavisConfig.cmake.in
  ${PROJECT_BINARY_DIR}/plavisConfig.cmake INSTALL_DESTINATION ${PLAVIS_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/plavisConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/plavisConfig.cmake ${PROJECT_BINARY_DIR}/plavisConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/PlavisDependencies.cmake DESTINATION ${PLAVIS_CMAKE_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/corpora/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/plavis/corpora)
if(NOT PLAVIS_ANALYSIS_ONLY)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiment/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/plavis/web)
endif()
