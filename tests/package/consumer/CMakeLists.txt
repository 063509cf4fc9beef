# A project outside plavis that uses the installed package, as a lab's own analysis code would
# (tests/package/check_package.cmake installs plavis, builds this and runs it).
cmake_minimum_required(VERSION 3.25)
project(plavis_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(plavis 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE plavis::analysis)
