# Programs against Malha's public headers only. Built in Malha's tree (MALHA_BUILD_EXAMPLES) and,
# by the test package.installed_examples, as a project of its own against an installed package:
#   cmake -S apps/examples -B build-examples -DCMAKE_PREFIX_PATH=P && cmake --build build-examples
cmake_minimum_required(VERSION 3.18)
project(malha_examples LANGUAGES CXX)

if(NOT TARGET Malha::malha)
  find_package(Malha 0.1 REQUIRED)
endif()

foreach(example hang_sheet inflate_mesh topology_report)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE Malha::malha)
endforeach()
