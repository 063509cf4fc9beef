# The suite's outside dependencies, found the same way by the build (CMakeLists.txt) and by a
# project that uses an installed plavis (plavisConfig.cmake): Debian 12 packages only
# (docs/ARCHITECTURE.md, "Dependencies"). In plavisConfig.cmake each is a find_dependency, so a
# missing one makes find_package(plavis) fail with its name instead of a broken link.
#
# plavis_find_dependencies(ANALYSIS)  core and analysis: header libraries and libpng
# plavis_find_dependencies(SUITE)     everything else too: OpenCV, OpenGL, FFmpeg, ...
include(CMakeFindDependencyMacro)

macro(_plavis_find)
  if(PLAVIS_FINDING_FOR_CONSUMER)
    find_dependency(${ARGN})
  else()
    find_package(${ARGN} REQUIRED)
  endif()
endmacro()

macro(plavis_find_dependencies part)
  _plavis_find(nlohmann_json 3)
  if(NOT PLAVIS_FINDING_FOR_CONSUMER)
    _plavis_find(CLI11)  # the command line only
  endif()
  _plavis_find(Eigen3 3.3 NO_MODULE)
  _plavis_find(Boost 1.74)  # header-only Boost.Math and Boost.Random
  _plavis_find(PNG)
  if("${part}" STREQUAL "SUITE")
    _plavis_find_opencv()
    _plavis_find(PkgConfig)
    _plavis_find(Threads)
    # Each as an imported target PkgConfig::<NAME>.
    foreach(module OSMESA:osmesa EGL:egl SNDFILE:sndfile ESPEAK:espeak-ng HTTPLIB:cpp-httplib
                   SQLITE3:sqlite3
                   "FFMPEG:libavformat libavcodec libavutil libswscale libswresample")
      string(REPLACE ":" ";" module "${module}")
      list(GET module 0 prefix)
      list(GET module 1 packages)
      string(REPLACE " " ";" packages "${packages}")
      if(NOT TARGET PkgConfig::${prefix})
        pkg_check_modules(${prefix} REQUIRED IMPORTED_TARGET ${packages})
      endif()
    endforeach()
  endif()
endmacro()

# The tracker's image processing: Debian's OpenCV 4.6, only the modules used. The module
# packages (libopencv-{core,imgproc,imgcodecs,videoio}-dev) ship no CMake or pkg-config file
# (those come with the libopencv-dev metapackage, which pulls all of OpenCV): without one, the
# headers and the four libraries are found directly, as the same imported targets.
macro(_plavis_find_opencv)
  find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs videoio)
  if(NOT OpenCV_FOUND)
    find_path(PLAVIS_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
    foreach(module core imgproc imgcodecs videoio)
      if(NOT TARGET opencv_${module})
        find_library(PLAVIS_OPENCV_${module} opencv_${module} REQUIRED)
        add_library(opencv_${module} SHARED IMPORTED)
        set_target_properties(opencv_${module} PROPERTIES
          IMPORTED_LOCATION ${PLAVIS_OPENCV_${module}}
          INTERFACE_INCLUDE_DIRECTORIES ${PLAVIS_OPENCV_INCLUDE})
      endif()
    endforeach()
  endif()
endmacro()
