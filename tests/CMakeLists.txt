# Tests include their helpers as "tests/..." from the source root.
include_directories(${PROJECT_SOURCE_DIR})

find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per layer keeps link time down on two cores; CGAL only where the oracle needs it.
add_executable(topology_tests
  topology/halfedge_mesh_test.cpp
  topology/validation_test.cpp
  topology/weld_test.cpp
  topology/grid_test.cpp
  topology/grid_walk_test.cpp
  topology/mesh_generators_test.cpp)
target_link_libraries(topology_tests PRIVATE Malha::topology Malha::io GTest::gtest_main malha_warnings)
target_compile_definitions(topology_tests PRIVATE MALHA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(topology_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

add_executable(io_tests
  io/mesh_io_test.cpp
  io/vtu_reader_test.cpp
  io/checkpoint_test.cpp)
target_link_libraries(io_tests PRIVATE Malha::io nlohmann_json::nlohmann_json GTest::gtest_main malha_warnings)
target_compile_definitions(io_tests PRIVATE MALHA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(io_tests DISCOVERY_TIMEOUT 60)

find_package(CGAL REQUIRED)
add_executable(cgal_oracle_tests topology/cgal_oracle_test.cpp solver/contact/self_contact_cgal_test.cpp
  solver/contact/obstacle_faces_cgal_test.cpp)
target_link_libraries(cgal_oracle_tests PRIVATE Malha::io CGAL::CGAL GTest::gtest_main)
target_compile_definitions(cgal_oracle_tests PRIVATE MALHA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(cgal_oracle_tests DISCOVERY_TIMEOUT 60)

# The program itself: exit codes and messages on real files.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh)
set(DATA ${PROJECT_SOURCE_DIR}/data)
add_test(NAME cli.inspect_json COMMAND ${EXPECT} 0 "\"euler_characteristic\": 2"
  $<TARGET_FILE:malha> inspect ${DATA}/cube.off --json)
add_test(NAME cli.inspect_weld_closes_uv_sphere COMMAND ${EXPECT} 0 "closed +yes"
  $<TARGET_FILE:malha> inspect ${DATA}/uv_sphere_seams.obj --weld auto)
# inspect welds as simulate does; unwelded it says what welding closes, never "no problems".
add_test(NAME cli.inspect_welds_by_default COMMAND ${EXPECT} 0 "unwelded, as the file has it: 1 boundary loop, not closed"
  $<TARGET_FILE:malha> inspect ${DATA}/uv_sphere_seams.obj)
add_test(NAME cli.inspect_no_weld_says_what_welding_closes COMMAND ${EXPECT} 0
  "welded as a simulation welds it .*: 0 boundary loops, closed, genus 0, 31 vertices merged"
  $<TARGET_FILE:malha> inspect ${DATA}/uv_sphere_seams.obj --no-weld)
add_test(NAME cli.inspect_malformed_exits_2 COMMAND ${EXPECT} 2 "bad_header.off:1: bad header"
  $<TARGET_FILE:malha> inspect ${DATA}/malformed/bad_header.off)
add_test(NAME cli.inspect_missing_file_exits_2 COMMAND ${EXPECT} 2 "cannot open"
  $<TARGET_FILE:malha> inspect ${DATA}/no_such.off)
add_test(NAME cli.inspect_bad_weld_exits_2 COMMAND ${EXPECT} 2 "--weld"
  $<TARGET_FILE:malha> inspect ${DATA}/cube.off --weld nope)
add_test(NAME cli.inspect_empty_weld_exits_2 COMMAND ${EXPECT} 2 "--weld: '' is not"
  $<TARGET_FILE:malha> inspect ${DATA}/cube.off --weld "")
add_test(NAME cli.inspect_hex_weld_exits_2 COMMAND ${EXPECT} 2 "--weld: '0x10' is not"
  $<TARGET_FILE:malha> inspect ${DATA}/cube.off --weld 0x10)
add_test(NAME cli.inspect_help COMMAND ${EXPECT} 0 "--weld"
  $<TARGET_FILE:malha> inspect --help)
add_test(NAME cli.help COMMAND ${EXPECT} 0 "inspect" $<TARGET_FILE:malha> --help)
add_test(NAME cli.version COMMAND ${EXPECT} 0 "^malha ${PROJECT_VERSION}$" $<TARGET_FILE:malha> --version)
add_test(NAME cli.no_command_exits_2 COMMAND ${EXPECT} 2 "subcommand" $<TARGET_FILE:malha>)

add_executable(solver_tests
  solver/terms/elastic_model_test.cpp
  solver/terms/term_test.cpp
  solver/terms/membrane_test.cpp
  solver/terms/bending_test.cpp
  solver/terms/cantilever_test.cpp
  solver/initial_conditions_test.cpp
  solver/terms/row_blocks_test.cpp
  solver/terms/uv_parameters_test.cpp
  solver/terms/mesh_surfaces_test.cpp
  solver/discretization/geometry_test.cpp
  solver/integrators/dof_map_test.cpp
  solver/integrators/lbfgs_pairs_test.cpp
  solver/integrators/paper_scheme_test.cpp
  solver/integrators/implicit_newton_test.cpp
  solver/integrators/factor_reuse_test.cpp
  solver/integrators/symplectic_euler_test.cpp
  solver/contact/collision_test.cpp
  solver/contact/obstacle_drawing_test.cpp
  solver/contact/sampled_obstacle_test.cpp
  solver/contact/self_contact_test.cpp
  solver/contact/obstacle_faces_test.cpp
  solver/step_watch_test.cpp
  solver/energy_balance_test.cpp
  io/scene_test.cpp)
target_link_libraries(solver_tests PRIVATE Malha::solver Malha::io GTest::gtest_main malha_warnings)
target_compile_definitions(solver_tests PRIVATE MALHA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# The normals' Eigen-form reference must round as geometry.cpp does (no FMA contraction), or
# its bit-for-bit comparison would depend on the compiler's target.
set_source_files_properties(solver/discretization/geometry_test.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
gtest_discover_tests(solver_tests DISCOVERY_TIMEOUT 60)

set(SCENES ${PROJECT_SOURCE_DIR}/data/scenes)
set(SIMOUT ${CMAKE_CURRENT_BINARY_DIR}/simulate_out)
add_test(NAME cli.simulate_figure1 COMMAND ${EXPECT} 0 "max fixed-point drift 0,"
  $<TARGET_FILE:malha> simulate ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/f1 --steps 20 --overwrite)
add_test(NAME cli.simulate_refuses_nonempty_dir COMMAND ${EXPECT} 2 "not empty"
  $<TARGET_FILE:malha> simulate ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/f1 --steps 1)
set_tests_properties(cli.simulate_refuses_nonempty_dir PROPERTIES DEPENDS cli.simulate_figure1)
add_test(NAME cli.simulate_bad_scene_exits_2 COMMAND ${EXPECT} 2 "surface.rows: value 1 out of range"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/bad_scene.json --out ${SIMOUT}/bad)

# Generated meshes (malha generate) and the data/meshes they made; the mesh scenes run.
set(GENOUT ${CMAKE_CURRENT_BINARY_DIR}/generate_out)
file(MAKE_DIRECTORY ${GENOUT})
add_test(NAME cli.generate_uv_sphere COMMAND ${EXPECT} 0 "uv_sphere.obj: 115 vertices \\(86 welded\\), 96 faces, Euler characteristic 2, closed"
  $<TARGET_FILE:malha> generate sphere --rows 9 --cols 12 --out ${GENOUT}/uv_sphere.obj --overwrite)
add_test(NAME cli.generate_refuses_an_existing_file COMMAND ${EXPECT} 2 "uv_sphere.obj: exists \\(pass --overwrite"
  $<TARGET_FILE:malha> generate sphere --rows 9 --cols 12 --out ${GENOUT}/uv_sphere.obj)
set_tests_properties(cli.generate_refuses_an_existing_file PROPERTIES DEPENDS cli.generate_uv_sphere)
# A scene whose path is not UTF-8 (a summary cannot record it) is refused before DIR is made.
add_test(NAME cli.simulate_non_utf8_scene_path_exits_2 COMMAND ${EXPECT} 2 "the scene's path is not valid UTF-8"
  sh -c "mkdir -p \"$3\" && bad=\"$3/$(printf 'scene\\377')\" && cp \"$2\" \"$bad.json\" && rm -rf \"$3/out\" &&
         { \"$1\" simulate \"$bad.json\" --out \"$3/out\"; rc=$?; [ ! -e \"$3/out\" ] || exit 9; exit $rc; }"
  sh $<TARGET_FILE:malha> ${SCENES}/figure1_two_fixed_points.json ${SIMOUT}/utf8)
# A dangling symlink at --out is something there: refused, and the link stays.
add_test(NAME cli.generate_refuses_a_dangling_symlink COMMAND ${EXPECT} 2 "dangling.obj: exists \\(pass --overwrite"
  sh -c "mkdir -p \"$2\" && rm -f \"$2/dangling.obj\" && ln -s /nonexistent/x.obj \"$2/dangling.obj\" &&
         { \"$1\" generate plane --out \"$2/dangling.obj\"; rc=$?; [ -L \"$2/dangling.obj\" ] || exit 9; exit $rc; }"
  sh $<TARGET_FILE:malha> ${GENOUT})
# The memory a generated mesh needs is checked before it is generated (the process's limits).
add_test(NAME cli.generate_over_the_memory_limit_exits_2 COMMAND ${EXPECT} 2 "plane of about 2.63e\\+05 vertices needs about 0.2 GB"
  env MALHA_MAX_MEMORY_BYTES=100000000 $<TARGET_FILE:malha> generate plane --rows 512 --cols 512 --out ${GENOUT}/big.obj)
add_test(NAME cli.generate_off_with_vt_exits_2 COMMAND ${EXPECT} 2 "OFF has no texture coordinates"
  $<TARGET_FILE:malha> generate torus --out ${GENOUT}/torus.off)
add_test(NAME cli.generate_bad_kind_exits_2 COMMAND ${EXPECT} 2 "KIND: cube not in"
  $<TARGET_FILE:malha> generate cube --out ${GENOUT}/cube.obj)
add_test(NAME cli.generate_bad_size_exits_2 COMMAND ${EXPECT} 2 "generator: the genus-2 surface's level must be in"
  $<TARGET_FILE:malha> generate genus2 --level 0 --out ${GENOUT}/g.off)
add_test(NAME cli.generate_non_finite_length_exits_2 COMMAND ${EXPECT} 2 "--radius: nan is not a length in"
  $<TARGET_FILE:malha> generate irregular_sphere --radius nan --out ${GENOUT}/nan.obj)
add_test(NAME cli.generate_too_many_rows_exits_2 COMMAND ${EXPECT} 2 "--rows: 100000 is outside"
  $<TARGET_FILE:malha> generate plane --rows 100000 --out ${GENOUT}/big.obj)
add_test(NAME cli.data_meshes_are_current COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/data_meshes.sh
  $<TARGET_FILE:malha> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/data_meshes)
foreach(scene mesh_hang_irregular_sphere mesh_drop_genus2 mesh_inflate_uv_sphere mesh_drape_uv_sheet)
  add_test(NAME cli.simulate_${scene} COMMAND ${EXPECT} 0 "max fixed-point drift 0,"
    $<TARGET_FILE:malha> simulate ${SCENES}/${scene}.json --out ${SIMOUT}/${scene} --steps 40 --overwrite)
endforeach()

# The self-contact scenes into their contact (the sphere touches itself from step 81, the
# twisted cylinder from step 238; its rings' paths leave rounding in the drift).
add_test(NAME cli.simulate_self_sphere_crushed COMMAND ${EXPECT} 0 "max fixed-point drift 0,"
  $<TARGET_FILE:malha> simulate ${SCENES}/self_sphere_crushed.json --out ${SIMOUT}/self_sphere_crushed --steps 120 --overwrite)
add_test(NAME cli.self_cylinder_scene_is_current COMMAND sh -c
  "/usr/bin/python3 ${SCENES}/self_cylinder_twists.py | cmp - ${SCENES}/self_cylinder_twists.json")
add_test(NAME cli.simulate_self_cylinder_twists COMMAND ${EXPECT} 0 "max fixed-point drift [0-9.e-]+, max seam gap 0$"
  $<TARGET_FILE:malha> simulate ${SCENES}/self_cylinder_twists.json --out ${SIMOUT}/self_cylinder_twists --steps 260 --overwrite)

# The same frames on 1, 2 and 4 threads (a build without OpenMP has one).
if(MALHA_OPENMP)
  add_test(NAME cli.threads_same_frames COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/threads.sh
    $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/threads)
endif()
add_test(NAME cli.simulate_bad_threads_exits_2 COMMAND ${EXPECT} 2 "--threads"
  $<TARGET_FILE:malha> simulate ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/threads0 --threads 0)

# The output directory: nothing a user has there is lost, no two runs share one.
foreach(case setup_failure user_files no_manifest planted_tmp killed_tmp lock replaced signal signal_in_step resume resume_paper_rows resume_self_contact inputs)
  add_test(NAME cli.run_directory_${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_directory.sh ${case}
    $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/run_directory)
endforeach()
# Frames, logs and summaries reach the disk before they count (strace), unless --no-fsync.
add_test(NAME cli.durable_writes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/durable.sh
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/durable)
# ParaView frames through a real reader (Debian's python3-meshio).
add_test(NAME cli.vtu_roundtrip COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/vtu_roundtrip.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/vtu_roundtrip)
# malha export's glTF, read back with struct and with three.js's GLTFLoader in Chromium.
add_test(NAME cli.gltf_export COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/gltf_export.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/gltf_export)
# The viewer page in headless Chromium, and malha render's pictures.
add_test(NAME cli.viewer_browser COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/viewer_browser.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/viewer_browser)
set_tests_properties(cli.viewer_browser PROPERTIES TIMEOUT 300)
# Progress lines and the partial summary.
add_test(NAME cli.mesh_layout COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/mesh_layout.py
  $<TARGET_FILE:malha> ${CMAKE_CURRENT_BINARY_DIR}/mesh_layout)
add_test(NAME cli.sweep_signal_stops_its_entries COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_signal.sh
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/sweep_signal)
add_test(NAME cli.read_back_refuses_edited_files COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/read_back.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/read_back)
add_test(NAME cli.sweep COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/sweep_out)
add_test(NAME cli.progress COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/progress.py
  $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/progress)
foreach(integrator implicit quasi_newton quasi_newton_newton)
  add_test(NAME cli.run_directory_resume_${integrator} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_directory.sh resume_implicit
    $<TARGET_FILE:malha> ${SCENES} ${CMAKE_CURRENT_BINARY_DIR}/run_directory ${integrator})
endforeach()
add_test(NAME cli.simulate_dt_nan_exits_2 COMMAND ${EXPECT} 2 "--dt: .* is not a finite number"
  $<TARGET_FILE:malha> simulate ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/nan --dt nan)
add_test(NAME cli.simulate_number_out_of_range_exits_2 COMMAND ${EXPECT} 2 "huge_number.json: JSON"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/huge_number.json --out ${SIMOUT}/huge)
add_test(NAME cli.simulate_tiny_epsilon_exits_2 COMMAND ${EXPECT} 2 "obstacles\\[0\\]: obstacle needs .* samples"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/tiny_epsilon.json --out ${SIMOUT}/tiny)
add_test(NAME cli.simulate_grid_beyond_memory_exits_2 COMMAND ${EXPECT} 2 "surface: 16785409 DOFs need about .* GB, more than"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/grid_too_big.json --out ${SIMOUT}/big)
# A value repeated in a sweep's lists is planned once.
add_test(NAME cli.sweep_repeated_values_plan_once COMMAND ${EXPECT} 0 "manifest.json: 1 entries"
  /bin/bash -c "rm -rf ${SIMOUT}/repeated && exec $<TARGET_FILE:malha> sweep ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/repeated --integrators paper paper --dt 0.03 0.03 0.03 --no-reference --duration 0.24 --plan-only")
# A sweep directory that cannot be made (under a plain file) is the user's to fix: exit 2.
add_test(NAME cli.sweep_out_under_a_file_exits_2 COMMAND ${EXPECT} 2 "plain_file/sweep: Not a directory"
  /bin/bash -c "mkdir -p ${SIMOUT} && touch ${SIMOUT}/plain_file && exec $<TARGET_FILE:malha> sweep ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/plain_file/sweep --integrators paper --no-reference --duration 0.24 --dt 0.03")
# An ESC and a newline in a file name reach the terminal as \\x1b and \\x0a.
add_test(NAME cli.control_bytes_in_a_path_are_escaped COMMAND ${EXPECT} 2 "a\\\\x1b\\[31mred\\\\x0a\\.json: cannot open"
  /bin/bash -c "exec $<TARGET_FILE:malha> simulate \"$(printf '${SIMOUT}/a\\033[31mred\\n.json')\" --out ${SIMOUT}/escaped")
# 1500^2 nodes (14.7 GB estimated) under a 3 GB address-space limit: refused at once, not an
# out-of-memory death after the allocation (MemAvailable alone would let it start). Not under
# AddressSanitizer, whose shadow memory alone is terabytes of address space.
if(NOT MALHA_SANITIZE)
  add_test(NAME cli.simulate_over_the_rlimit_exits_2 COMMAND ${EXPECT} 2 "more than the [0-3]\\.[0-9] GB available"
    /bin/bash -c "ulimit -v 3000000 && exec $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/grid_over_rlimit.json --out ${SIMOUT}/rlimit")
endif()
add_test(NAME cli.simulate_memory_limit_is_settable COMMAND ${EXPECT} 2 "more than the 0.0 GB available"
  env MALHA_MAX_MEMORY_BYTES=1e6 $<TARGET_FILE:malha> simulate ${SCENES}/figure1_two_fixed_points.json --out ${SIMOUT}/limit)
# Set-up errors raised past the scene reader (an integrator's refusal, the DOF map) name the
# scene file and the key, and exit 2.
add_test(NAME cli.simulate_integrator_refusal_names_scene_and_key COMMAND ${EXPECT} 2
  "explicit_paper_rows.json: constraints: the explicit integrator"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/explicit_paper_rows.json --out ${SIMOUT}/refusal)
add_test(NAME cli.simulate_every_node_fixed_names_scene_and_key COMMAND ${EXPECT} 2
  "every_node_fixed.json: fixed: every vertex is fixed"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/every_node_fixed.json --out ${SIMOUT}/allfixed)
add_test(NAME cli.simulate_tiny_dt_with_duration_exits_2 COMMAND ${EXPECT} 2 "--dt: duration / dt is more than 1e8 steps"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/duration_scene.json --out ${SIMOUT}/tinydt --dt 1e-19)
add_test(NAME cli.simulate_node_index_does_not_wrap COMMAND ${EXPECT} 2 "fixed\\[0\\].node: \\[4294967299, 4294967299\\] is outside"
  $<TARGET_FILE:malha> simulate ${PROJECT_SOURCE_DIR}/data/malformed/node_index_wraps.json --out ${SIMOUT}/wrap)

# The examples (apps/examples) run, each checking what it shows; then the same examples built
# against the installed package (CMake and pkg-config), so the package cannot silently break.
if(MALHA_BUILD_EXAMPLES)
  add_test(NAME example.hang_sheet COMMAND ${EXPECT} 0 "^fixed corners moved by 0 m$" $<TARGET_FILE:hang_sheet>)
  add_test(NAME example.inflate_mesh COMMAND ${EXPECT} 0 "largest seam gap 0 m"
    $<TARGET_FILE:inflate_mesh> ${DATA}/meshes/uv_sphere.obj)
  add_test(NAME example.inflate_mesh_reports_seams COMMAND ${EXPECT} 0 "seams: [1-9][0-9]* edges in 1 curves"
    $<TARGET_FILE:inflate_mesh> ${DATA}/meshes/uv_sphere.obj)
  add_test(NAME example.topology_report COMMAND ${EXPECT} 0 "\"genus\": 2" $<TARGET_FILE:topology_report> ${DATA}/meshes/genus2.off)
  add_test(NAME example.topology_report_malformed_exits_2 COMMAND ${EXPECT} 2 "bad_header.off:1: bad header"
    $<TARGET_FILE:topology_report> ${DATA}/malformed/bad_header.off)
  # A sanitized Malha needs sanitized users.
  set(consumer_flags "${CMAKE_CXX_FLAGS}")
  if(MALHA_SANITIZE)
    string(APPEND consumer_flags " -fsanitize=address,undefined")
  endif()
  add_test(NAME package.installed_examples COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/installed_examples.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER} "${consumer_flags}")
  set_tests_properties(package.installed_examples PROPERTIES TIMEOUT 600)
endif()

# The Python package (apps/python) against the program, with Debian's pytest.
if(MALHA_PYTHON)
  add_test(NAME python.pytest COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;MALHA_EXE=$<TARGET_FILE:malha>;MALHA_DATA=${DATA}")
  # The README's Python example: a stiffer sheet sags less, and the chart is drawn.
  add_test(NAME example.eta_sweep_python COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/apps/examples/eta_sweep.py
    ${CMAKE_CURRENT_BINARY_DIR}/eta_sweep.png)
  set_tests_properties(example.eta_sweep_python PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
