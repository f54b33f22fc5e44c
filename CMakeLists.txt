cmake_minimum_required(VERSION 3.18)
project(malha VERSION 0.1.0 LANGUAGES CXX)

# Malha: Terzopoulos's simplified elastically deformable surfaces with the Unicamp paper's
# fixed points, seam-correct operators and sampled-obstacle collisions.
# One target per layer, a one-way chain: topology <- solver <- io <- apps (io reads scene files
# into the solver's typed options and writes its results).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MALHA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MALHA_BUILD_EXAMPLES "Build apps/examples (programs against the library's public headers)" ON)
# Static libraries by default, shared with -DBUILD_SHARED_LIBS=ON; position-independent either
# way, so a static Malha links into a shared library or a Python module.
option(BUILD_SHARED_LIBS "Build the three libraries as shared objects" OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(BUILD_SHARED_LIBS)
  set(MALHA_LIBRARY_KIND shared)
else()
  set(MALHA_LIBRARY_KIND static)
endif()
option(MALHA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MALHA_WERROR "Treat warnings as errors" OFF)
option(MALHA_SANITIZE "Build everything with AddressSanitizer and UBSan (clang or gcc)" OFF)
option(MALHA_FUZZ "Build the libFuzzer harnesses of the readers (clang; implies MALHA_SANITIZE)" OFF)
if(MALHA_FUZZ)
  set(MALHA_SANITIZE ON)
endif()
if(MALHA_SANITIZE)
  # Every target, libraries included, so a fault anywhere is caught; UBSan stops at the first.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(MALHA_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # compressed ParaView frames (io/vtk_io.cpp, io/vtu_reader.cpp)
find_package(CGAL REQUIRED)  # obstacle point sets and search trees (solver/contact/obstacle.cpp only)

# Debian 12 ships SuiteSparse without CMake package files: locate the two libraries by hand.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
# Installed with the package (Malha::suitesparse) because a static solver needs it at link
# time; no public header includes SuiteSparse, so the consumer sees only the libraries' names.
add_library(malha_suitesparse INTERFACE)
set_target_properties(malha_suitesparse PROPERTIES EXPORT_NAME suitesparse)
target_include_directories(malha_suitesparse SYSTEM INTERFACE $<BUILD_INTERFACE:${SUITESPARSE_INCLUDE_DIR}>)
target_link_libraries(malha_suitesparse INTERFACE
  $<BUILD_INTERFACE:${CHOLMOD_LIBRARY};${UMFPACK_LIBRARY};${SUITESPARSE_CONFIG_LIBRARY}>
  $<INSTALL_INTERFACE:cholmod;umfpack;suitesparseconfig>)

# Public headers are included as "malha/<layer>/...", in this tree as once installed: the
# build tree's include root holds malha/topology, malha/solver and malha/io as links to the
# layers' folders, so a header means the same thing to Malha and to its users.
set(MALHA_BUILD_INCLUDE ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${MALHA_BUILD_INCLUDE}/malha)
foreach(layer topology solver io)
  if(NOT IS_SYMLINK ${MALHA_BUILD_INCLUDE}/malha/${layer})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${layer} ${MALHA_BUILD_INCLUDE}/malha/${layer} SYMBOLIC)
  endif()
endforeach()
include(GNUInstallDirs)

# Warnings as an interface target, so every layer builds with the same set.
add_library(malha_warnings INTERFACE)
target_compile_options(malha_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(MALHA_WERROR)
  target_compile_options(malha_warnings INTERFACE -Werror)
endif()

# ---- topology: half-edge mesh, validation, welding, grid generators and walks --------------
add_library(malha_topology
  topology/halfedge_mesh.cpp
  topology/polygon_soup.cpp
  topology/soup_analysis.cpp
  topology/mesh_report.cpp
  topology/weld.cpp
  topology/grid.cpp
  topology/grid_walk.cpp
  topology/mesh_generators.cpp
  topology/validity.cpp)
add_library(Malha::topology ALIAS malha_topology)
target_include_directories(malha_topology PUBLIC $<BUILD_INTERFACE:${MALHA_BUILD_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(malha_topology PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:malha_warnings>)
target_compile_features(malha_topology PUBLIC cxx_std_17)

# ---- solver: discretization, terms, integrators, contact, linear algebra --------------------
add_library(malha_solver
  solver/discretization/operators.cpp
  solver/discretization/geometry.cpp
  solver/discretization/lumping.cpp
  solver/terms/block_hessian.cpp
  solver/terms/operator_products.cpp
  solver/terms/block_scatter.cpp
  solver/terms/row_blocks.cpp
  solver/terms/grid_kernels.cpp
  solver/terms/stretch.cpp
  solver/terms/bending.cpp
  solver/terms/hinge_set.cpp
  solver/terms/hinge_bending.cpp
  solver/terms/elastic_model.cpp
  solver/terms/loads.cpp
  solver/integrators/fixed_points.cpp
  solver/integrators/dof_map.cpp
  solver/integrators/integrator.cpp
  solver/integrators/paper_scheme.cpp
  solver/integrators/incremental_potential.cpp
  solver/integrators/implicit_newton.cpp
  solver/integrators/lbfgs_pairs.cpp
  solver/integrators/quasi_newton.cpp
  solver/integrators/symplectic_euler.cpp
  solver/contact/rigid_motion.cpp
  solver/contact/obstacle.cpp
  solver/contact/obstacle_drawing.cpp
  solver/contact/collision.cpp
  solver/contact/proximity.cpp
  solver/contact/surface_pairs.cpp
  solver/contact/self_contact.cpp
  solver/contact/obstacle_faces.cpp
  solver/linear/linear_solver.cpp
  solver/linear/conjugate_gradients.cpp
  solver/problem.cpp
  solver/initial_conditions.cpp
  solver/parallel.cpp
  solver/memory_limit.cpp
  solver/energy_balance.cpp
  solver/simulation.cpp)
add_library(Malha::solver ALIAS malha_solver)
target_link_libraries(malha_solver PUBLIC Malha::topology
  PRIVATE malha_suitesparse CGAL::CGAL $<BUILD_INTERFACE:malha_warnings>)
# The grid kernels' SIMD versions must round as the baseline does: no contraction into FMA.
# Their staging copies stay vector loops: as memcpy calls (rep movsq) they cost 13% of bending.
set_source_files_properties(solver/terms/grid_kernels.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;$<$<CXX_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>")
# The normals' square roots run on SIMD lanes only where they need not set errno nor honour
# a changed rounding mode (CGAL's -frounding-math; this file uses no interval arithmetic).
set_source_files_properties(solver/discretization/geometry.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-rounding-math")
# The kernels' threads (solver/parallel.hpp): OpenMP's persistent team and static schedules
# cost a few microseconds a loop, which a 0.1 ms kernel can afford; results do not depend on
# the thread count (solver/terms/block_scatter.hpp, grid_kernels.hpp).
option(MALHA_OPENMP "Run the solver's kernels on every core (OpenMP)" ON)
if(MALHA_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(malha_solver PRIVATE OpenMP::OpenMP_CXX)  # no public header uses it
endif()

# ---- io: OFF/OBJ meshes, scene files into the solver's options -----------------------------
add_library(malha_io
  io/mesh_io.cpp
  io/vtk_io.cpp
  io/vtu_reader.cpp
  io/mesh_layout.cpp
  io/scene.cpp
  io/json_text.cpp
  io/topology_json.cpp
  io/sweep_results.cpp
  io/checkpoint.cpp
  io/run_directory.cpp
  io/csv_log.cpp
  io/paraview_output.cpp
  io/gltf_io.cpp
  io/scene_run.cpp
  io/version.cpp)
add_library(Malha::io ALIAS malha_io)
set_source_files_properties(io/version.cpp PROPERTIES COMPILE_DEFINITIONS MALHA_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(malha_io PUBLIC Malha::topology Malha::solver
  PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB $<BUILD_INTERFACE:malha_warnings>)
foreach(layer topology solver io)
  set_target_properties(malha_${layer} PROPERTIES EXPORT_NAME ${layer} VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
endforeach()
# Malha::malha: the three layers at once.
add_library(malha_all INTERFACE)
add_library(Malha::malha ALIAS malha_all)
set_target_properties(malha_all PROPERTIES EXPORT_NAME malha)
target_link_libraries(malha_all INTERFACE Malha::topology Malha::solver Malha::io)

# ---- apps ---------------------------------------------------------------------------------
add_executable(malha
  apps/malha/main.cpp
  apps/malha/inspect_command.cpp
  apps/malha/simulate_command.cpp
  apps/malha/progress.cpp
  apps/malha/view_command.cpp
  apps/malha/serve.cpp
  apps/malha/run_reader.cpp
  apps/malha/export_command.cpp
  apps/malha/sweep.cpp
  apps/malha/sweep_command.cpp
  apps/malha/generate_command.cpp)
target_link_libraries(malha PRIVATE Malha::io Malha::solver nlohmann_json::nlohmann_json CLI11::CLI11 malha_warnings)
# The viewer page's template, compiled in (apps/malha/viewer.html).
file(READ ${PROJECT_SOURCE_DIR}/apps/malha/viewer.html MALHA_VIEWER_HTML)
configure_file(${PROJECT_SOURCE_DIR}/apps/malha/viewer_html.hpp.in ${PROJECT_BINARY_DIR}/generated/viewer_html.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/malha/viewer.html)
# The sweep's chart script, compiled in the same way (apps/malha/sweep_charts.py).
file(READ ${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts.py MALHA_SWEEP_CHARTS_PY)
configure_file(${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts_py.hpp.in ${PROJECT_BINARY_DIR}/generated/sweep_charts_py.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts.py)
target_include_directories(malha PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)

if(MALHA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_mesh_build apps/bench/bench_mesh_build.cpp)
  target_link_libraries(bench_mesh_build PRIVATE Malha::io Malha::solver Malha::topology CGAL::CGAL
    benchmark::benchmark)
  add_executable(bench_mesh_step apps/bench/bench_mesh_step.cpp)
  target_link_libraries(bench_mesh_step PRIVATE Malha::solver benchmark::benchmark)
  add_executable(bench_kernels apps/bench/bench_kernels.cpp)
  target_link_libraries(bench_kernels PRIVATE Malha::solver Malha::topology benchmark::benchmark)
  add_executable(bench_step apps/bench/bench_step.cpp)
  target_link_libraries(bench_step PRIVATE Malha::solver benchmark::benchmark)
  add_executable(bench_collision apps/bench/bench_collision.cpp)
  target_link_libraries(bench_collision PRIVATE Malha::solver benchmark::benchmark)
  add_executable(bench_self_contact apps/bench/bench_self_contact.cpp)
  target_link_libraries(bench_self_contact PRIVATE Malha::io Malha::solver benchmark::benchmark)
  add_executable(bench_accuracy apps/bench/bench_accuracy.cpp)
  target_link_libraries(bench_accuracy PRIVATE Malha::io Malha::solver)
  add_executable(bench_stability apps/bench/bench_stability.cpp)
  target_link_libraries(bench_stability PRIVATE Malha::solver)
endif()

# ---- the installed package: cmake --install build --prefix P -------------------------------
# P/include/malha/<layer>/*.hpp (files named *_impl.hpp are internal and stay behind),
# P/lib/libmalha_<layer>.{a,so}, P/lib/cmake/Malha (find_package(Malha), targets Malha::topology,
# Malha::solver, Malha::io and Malha::malha), P/lib/pkgconfig/malha.pc and P/bin/malha.
if(BUILD_SHARED_LIBS)
  set_target_properties(malha PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
install(TARGETS malha_topology malha_solver malha_io malha_all malha_suitesparse EXPORT MalhaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS malha RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer topology solver io)
  install(DIRECTORY ${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/malha/${layer}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*_impl.hpp" EXCLUDE)
endforeach()
install(FILES solver/MODEL.md solver/DESIGN.md README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
set(MALHA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Malha)
install(EXPORT MalhaTargets NAMESPACE Malha:: DESTINATION ${MALHA_CMAKE_DIR})
# A static library's private dependencies link into its users: the package finds them again.
if(BUILD_SHARED_LIBS)
  set(MALHA_STATIC_DEPENDENCIES "")
else()
  set(MALHA_STATIC_DEPENDENCIES "find_dependency(CGAL)\nfind_dependency(nlohmann_json 3)\nfind_dependency(ZLIB)")
  if(MALHA_OPENMP)
    string(APPEND MALHA_STATIC_DEPENDENCIES "\nfind_dependency(OpenMP COMPONENTS CXX)")
  endif()
endif()
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/package/MalhaConfig.cmake @ONLY CONTENT [=[
# Malha @PROJECT_VERSION@: find_package(Malha) gives Malha::topology, Malha::solver, Malha::io
# and Malha::malha (all three). Built @MALHA_LIBRARY_KIND@.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.3 NO_MODULE)
@MALHA_STATIC_DEPENDENCIES@
include("${CMAKE_CURRENT_LIST_DIR}/MalhaTargets.cmake")
]=])
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/MalhaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/MalhaConfig.cmake ${PROJECT_BINARY_DIR}/package/MalhaConfigVersion.cmake
  DESTINATION ${MALHA_CMAKE_DIR})
# pkg-config: the prefix is found from the file's own place, so the install can move.
file(RELATIVE_PATH MALHA_PC_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
set(MALHA_PC_LIBS "-L\${libdir} -lmalha_io -lmalha_solver -lmalha_topology")
if(NOT BUILD_SHARED_LIBS)
  string(APPEND MALHA_PC_LIBS " -lcholmod -lumfpack -lsuitesparseconfig -lz")
  if(MALHA_OPENMP)
    string(APPEND MALHA_PC_LIBS " -fopenmp")
  endif()
endif()
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/package/malha.pc @ONLY CONTENT [=[
prefix=${pcfiledir}/@MALHA_PC_PREFIX@
libdir=${prefix}/@CMAKE_INSTALL_LIBDIR@
includedir=${prefix}/@CMAKE_INSTALL_INCLUDEDIR@

Name: malha
Description: Elastically deformable surfaces: half-edge topology, seam-correct solver, scene I/O
Version: @PROJECT_VERSION@
Requires: eigen3
Cflags: -I${includedir}
Libs: @MALHA_PC_LIBS@
]=])
install(FILES ${PROJECT_BINARY_DIR}/package/malha.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(MALHA_BUILD_EXAMPLES)
  add_subdirectory(apps/examples)
endif()

# Python bindings (apps/python), on by default where Debian's pybind11 is installed. A
# sanitized module cannot load into an unsanitized interpreter, so sanitizer builds go without.
# Debian's interpreter is the one with its numpy and pytest (another python3 may come first on
# PATH); -DPython3_EXECUTABLE=... chooses another. Found before pybind11, which then uses it.
set(MALHA_PYTHON_DEFAULT OFF)
if(NOT MALHA_SANITIZE)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
    set(MALHA_PYTHON_DEFAULT ${pybind11_FOUND})
  endif()
endif()
option(MALHA_PYTHON "Build the Python package malha (pybind11)" ${MALHA_PYTHON_DEFAULT})
if(MALHA_PYTHON)
  add_subdirectory(apps/python)
endif()

if(MALHA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(MALHA_FUZZ)
  foreach(reader off obj scene checkpoint summary result vtu)
    add_executable(fuzz_${reader} tests/fuzz/fuzz_${reader}.cpp)
    target_link_libraries(fuzz_${reader} PRIVATE Malha::io Malha::solver Malha::topology)
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The run directory reader is the program's (view, render, export).
  target_sources(fuzz_summary PRIVATE apps/malha/run_reader.cpp)
  target_include_directories(fuzz_summary PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_summary PRIVATE nlohmann_json::nlohmann_json)
  # The sweep's collect step is the program's too.
  target_sources(fuzz_result PRIVATE apps/malha/sweep.cpp)
  target_include_directories(fuzz_result PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_result PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(fuzz_result PRIVATE
    MALHA_FUZZ_RESULT_SCENE_FILE="${PROJECT_SOURCE_DIR}/tests/fuzz/result_scene.json")
endif()
