cmake_minimum_required(VERSION 3.25)
project(plavis VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Audiovisual speech perception research suite")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PLAVIS_BUILD_TESTS "Build the test suite" ON)
option(PLAVIS_BUILD_BENCH "Build the benchmarks" ON)
# The analysis-only build: core, analysis and a `plavis` executable with only the `analyze`
# commands. It needs the toolchain and five header packages (no OpenCV, FFmpeg, OpenGL, espeak
# or SQLite), so `bash run.sh demo` builds it first and shows the first reports within minutes
# of a fresh install, before the whole suite is installed and compiled (docs/BENCHMARKS.md,
# "A newcomer's machine").
option(PLAVIS_ANALYSIS_ONLY "Build only core, analysis and an analyze-only plavis" OFF)
# Sanitizers for every target (bash run.sh sanitize: address,undefined), and the libFuzzer
# harnesses of tests/fuzz (bash run.sh fuzz; Clang only: every target is instrumented for
# coverage and built with AddressSanitizer and UndefinedBehaviorSanitizer).
set(PLAVIS_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(PLAVIS_FUZZ "Build the libFuzzer harnesses of tests/fuzz (Clang)" OFF)
if(PLAVIS_SANITIZE)
  add_compile_options(-fsanitize=${PLAVIS_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PLAVIS_SANITIZE})
endif()
if(PLAVIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PLAVIS_FUZZ needs Clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
set(PLAVIS_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND PLAVIS_WARNINGS -Wno-restrict)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PlavisHelpers)
include(GNUInstallDirs)

include(PlavisDependencies)
if(PLAVIS_ANALYSIS_ONLY)
  plavis_find_dependencies(ANALYSIS)
  set(PLAVIS_BUILD_TESTS OFF)
  add_subdirectory(core)
  add_subdirectory(analysis)
  add_subdirectory(cli)
  include(PlavisPackage)
  return()
endif()
# The tracker's image processing, the stimuli module, the server's HTTP and SQLite,
# the speaker's speech: cmake/PlavisDependencies.cmake.
plavis_find_dependencies(SUITE)

if(PLAVIS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Layer order (ARCHITECTURE.md): core < analysis < corpora < tracker/model < ... < cli.
add_subdirectory(core)
add_subdirectory(analysis)
add_subdirectory(corpora/labels)
add_subdirectory(tracker)
add_subdirectory(stimuli)
add_subdirectory(corpora)
add_subdirectory(experiment)
add_subdirectory(cli)
if(PLAVIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(PLAVIS_BUILD_TESTS OR PLAVIS_FUZZ)
  add_subdirectory(tests/fuzz)  # the harnesses, or (in the test suite) their corpora replayed
endif()
if(PLAVIS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(PlavisPackage)
