find_package(Catch2 2 REQUIRED)
include(Catch)

# Every tests/test_*.cpp is part of the unit-test program; one TEST_CASE = one ctest test.
file(GLOB FORMATION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The sanitizer build (CI's build-asan/) leaves out the composition's bit-for-bit comparisons:
# the heaviest file to compile (2.5 min at -O1 under ASan, a third of that stage), whose runs on
# every config file it skips anyway; the Release build runs them.
if(FORMATION_SANITIZE)
  list(FILTER FORMATION_TEST_SOURCES EXCLUDE REGEX "test_split_compose\\.cpp$")
endif()
add_executable(formation_tests test_main.cpp ${FORMATION_TEST_SOURCES})
# test_main.cpp is Catch2's own implementation (CATCH_CONFIG_MAIN): not under test, so compiled at
# -O1 and, in a sanitizer build, not instrumented (measured alone: 27.6 s under ASan+UBSan at -Og,
# 12.9 s at -O1, 18.6 s at -O3).
set(FORMATION_TEST_MAIN_OPTIONS -O1)
if(FORMATION_SANITIZE)
  list(APPEND FORMATION_TEST_MAIN_OPTIONS -fno-sanitize=all)
endif()
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "${FORMATION_TEST_MAIN_OPTIONS}")
target_link_libraries(formation_tests PRIVATE formation::formation formation_warnings)
# Header-only helpers (support/*.hpp): shared with bench/ (the Scenario 1 wind, every plant feature
# on), and the tests' file helpers (sim_test_files.hpp).
target_include_directories(formation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Lets a test forbid Eigen heap allocation (Eigen::internal::set_is_malloc_allowed(false)).
target_compile_definitions(formation_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC
  FORMATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Eigen's no-malloc check works through eigen_assert, which NDEBUG removes: keep assertions on
# in the test program whatever the build type, so that the allocation tests can fail.
target_compile_options(formation_tests PRIVATE -UNDEBUG)
if(TARGET formation_sim_core)
  target_link_libraries(formation_tests PRIVATE formation_sim_core)
  target_compile_definitions(formation_tests PRIVATE FORMATION_HAVE_SIM_CORE=1)
endif()
# README.md's C++ blocks as include files (tests/test_readme_loop.cpp flies them as printed),
# written again at build time whenever README.md changes.
set(FORMATION_README_INC ${CMAKE_CURRENT_BINARY_DIR}/readme)
file(MAKE_DIRECTORY ${FORMATION_README_INC})
add_custom_command(OUTPUT ${FORMATION_README_INC}/readme_loops.inc ${FORMATION_README_INC}/readme_loops_underived.inc
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DOUT_DIR=${FORMATION_README_INC}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/readme/extract_cpp.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/readme/extract_cpp.cmake
  COMMENT "README.md's C++ blocks for test_readme_loop.cpp")
add_custom_target(formation_readme_loops DEPENDS ${FORMATION_README_INC}/readme_loops.inc)
add_dependencies(formation_tests formation_readme_loops)
target_include_directories(formation_tests PRIVATE ${FORMATION_README_INC})
catch_discover_tests(formation_tests)

# ---- the parameter checks as a microcontroller build compiles them: no exceptions, no RTTI ----
add_executable(validate_no_exceptions embedded/validate_no_exceptions.cpp)
target_link_libraries(validate_no_exceptions PRIVATE formation::formation formation_warnings)
target_compile_options(validate_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
add_test(NAME validate_no_exceptions COMMAND validate_no_exceptions)

# ---- the package as a consumer sees it: add_subdirectory() and find_package() -------------
add_test(NAME consumer_add_subdirectory
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_subdir
    -DMODE=subdirectory
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_install
    -DMODE=install
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_add_subdirectory consumer_find_package PROPERTIES TIMEOUT 600)
# README.md's C++ commands from a fresh build folder: the program-only build, the install, a
# find_package() consumer. The compiler cache, when there is one, through the environment (the
# commands stay the README's).
add_test(NAME consumer_readme_commands
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_readme
    -DMODE=readme
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_readme_commands PROPERTIES TIMEOUT 900)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set_tests_properties(consumer_readme_commands PROPERTIES ENVIRONMENT "CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt AND TARGET formation_sim)
  add_subdirectory(cli)
endif()

# ---- scripts/install_deps.sh: one install line per purpose (its --list: nothing installed) ----
add_test(NAME install_deps_sets
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_install_deps.sh)
set_tests_properties(install_deps_sets PROPERTIES TIMEOUT 60)

# ---- the plotting script on a real output folder (skipped when matplotlib is missing) ----
if(TARGET formation_sim)
  add_test(NAME plot_results_input
    COMMAND $<TARGET_FILE:formation_sim> ${PROJECT_SOURCE_DIR}/config/scenario1.yaml
            --out ${CMAKE_CURRENT_BINARY_DIR}/plot_input --quiet)
  set_tests_properties(plot_results_input PROPERTIES FIXTURES_SETUP plot_input)
  add_test(NAME plot_results
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_results.sh
            ${CMAKE_CURRENT_BINARY_DIR}/plot_input ${CMAKE_CURRENT_BINARY_DIR}/plot_scratch)
  set_tests_properties(plot_results PROPERTIES FIXTURES_REQUIRED plot_input SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/batch/CMakeLists.txt AND TARGET formation_sim)
  add_subdirectory(batch)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tune/CMakeLists.txt AND TARGET formation_sim AND FORMATION_TUNE_AVAILABLE)
  add_subdirectory(tune)
endif()
if(TARGET formation_sim)
  add_subdirectory(viewer)
endif()
if(TARGET formation_sim)
  # ... and on a scenario it has never seen: five UAVs, two controllers, another wind.
  add_test(NAME plot_results_unseen_input
    COMMAND $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_SOURCE_DIR}/scripts/five_uavs.yaml
            --out ${CMAKE_CURRENT_BINARY_DIR}/plot_unseen_input --quiet)
  set_tests_properties(plot_results_unseen_input PROPERTIES FIXTURES_SETUP plot_unseen_input)
  add_test(NAME plot_results_unseen
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_results.sh
            ${CMAKE_CURRENT_BINARY_DIR}/plot_unseen_input ${CMAKE_CURRENT_BINARY_DIR}/plot_unseen_scratch)
  set_tests_properties(plot_results_unseen PROPERTIES FIXTURES_REQUIRED plot_unseen_input SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
if(TARGET formation_sim)
  # ... and from the binary traces of the same run (--format npy): the same figures, byte for byte.
  add_test(NAME plot_results_npy_input
    COMMAND $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_SOURCE_DIR}/scripts/five_uavs.yaml
            --out ${CMAKE_CURRENT_BINARY_DIR}/plot_npy_input --quiet --format npy)
  set_tests_properties(plot_results_npy_input PROPERTIES FIXTURES_SETUP plot_npy_input)
  add_test(NAME plot_results_npy
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_npy.sh
            ${CMAKE_CURRENT_BINARY_DIR}/plot_unseen_input ${CMAKE_CURRENT_BINARY_DIR}/plot_npy_input
            ${CMAKE_CURRENT_BINARY_DIR}/plot_npy_scratch)
  set_tests_properties(plot_results_npy PROPERTIES FIXTURES_REQUIRED "plot_unseen_input;plot_npy_input"
                       SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
if(TARGET formation_sim)
  # ... and on a mission (take-off, formation changes, a scene): the two mission figures too.
  add_test(NAME plot_results_mission_input
    COMMAND $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_SOURCE_DIR}/cli/scenarios/schedule_takeoff.yaml
            --out ${CMAKE_CURRENT_BINARY_DIR}/plot_mission_input --quiet)
  set_tests_properties(plot_results_mission_input PROPERTIES FIXTURES_SETUP plot_mission_input)
  add_test(NAME plot_results_mission
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_results.sh
            ${CMAKE_CURRENT_BINARY_DIR}/plot_mission_input ${CMAKE_CURRENT_BINARY_DIR}/plot_mission_scratch
            mission_3d.png phases_errors.png)
  set_tests_properties(plot_results_mission PROPERTIES FIXTURES_REQUIRED plot_mission_input SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
if(TARGET formation_sim)
  # ... two and three runs in one figure (--overlay: Scenario 1, the same with another gain, the
  # physical Scenario 1 that diverges), and what every figure says, read from --manifest.
  add_test(NAME plot_results_overlay
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_overlay.sh $<TARGET_FILE:formation_sim>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plot_overlay_scratch)
  set_tests_properties(plot_results_overlay PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
if(TARGET formation_sim)
  # The per-phase table of that mission output: one row per controller, one column per phase.
  add_test(NAME phases_table_mission
    COMMAND bash -c "out=$(python3 \"$0\" \"$1\" --claim 0.05) || exit 1; rows=$(printf '%s\\n' \"$out\" | grep -Ec '^\\| (rbf_bsmc|bsmc|smc|mpc) \\|'); cols=$(printf '%s\\n' \"$out\" | grep -m1 '^| controller' | tr -cd '|' | wc -c); echo \"$out\"; [ \"$rows\" -eq 4 ] && [ \"$cols\" -eq 9 ]"
            ${PROJECT_SOURCE_DIR}/scripts/phases_table.py ${CMAKE_CURRENT_BINARY_DIR}/plot_mission_input)
  set_tests_properties(phases_table_mission PROPERTIES FIXTURES_REQUIRED plot_mission_input TIMEOUT 60)
endif()

# ---- examples/flight_stack: the controller in a flight stack's two-rate loop (float) ------
if(TARGET flight_stack)
  foreach(mode tracks heap_trap usage)
    add_test(NAME flight_stack_${mode}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flight_stack/check_flight_stack.sh ${mode} $<TARGET_FILE:flight_stack>)
  endforeach()
  add_test(NAME flight_stack_standalone
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/flight_stack_standalone
      -DCXX=${CMAKE_CXX_COMPILER}
      -DIN_TREE=$<TARGET_FILE:flight_stack>
      -P ${CMAKE_CURRENT_SOURCE_DIR}/flight_stack/standalone.cmake)
  set_tests_properties(flight_stack_tracks flight_stack_heap_trap flight_stack_usage PROPERTIES TIMEOUT 120)
  set_tests_properties(flight_stack_standalone PROPERTIES TIMEOUT 600)
endif()
if(TARGET formation_sim)
  # The clearance table of a run past a wall and a post: one row per controller, one column per
  # box, UAV 1's 0.23 m to the wall (0.5 m off its face, less the 0.27 m radius) as the minimum.
  add_test(NAME clearance_table_input
    COMMAND $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_SOURCE_DIR}/cli/clearance_pass.yaml
            --out ${CMAKE_CURRENT_BINARY_DIR}/clearance_table_input --quiet)
  set_tests_properties(clearance_table_input PROPERTIES FIXTURES_SETUP clearance_table_input)
  add_test(NAME clearance_table
    COMMAND bash -c "out=$(python3 \"$0\" \"$1\") || exit 1; echo \"$out\"; [ $(printf '%s\\n' \"$out\" | grep -Ec '^\\| (bsmc|smc) \\| 0\\.230 \\(UAV 1, 1\\.2 s\\) \\| 1\\.830 \\(UAV 2, 4\\.0 s\\) \\| none \\|$') -eq 2 ] && [ $(printf '%s\\n' \"$out\" | grep -m1 '^| controller' | tr -cd '|' | wc -c) -eq 5 ]"
            ${PROJECT_SOURCE_DIR}/scripts/clearance_table.py ${CMAKE_CURRENT_BINARY_DIR}/clearance_table_input)
  set_tests_properties(clearance_table PROPERTIES FIXTURES_REQUIRED clearance_table_input TIMEOUT 60)
endif()

# ---- src/ one way: no file includes a header of a layer above its own -------------------------
add_test(NAME src_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_layers.sh ${PROJECT_SOURCE_DIR}/src)

# ---- every shell script parses: at some syntax errors (a newline inside [[ ]]) bash stops reading
# with status 0, `bash -n` too, so a driver whose later case does not parse would pass every case
# unrun. What `bash -n` prints is the test ----
file(GLOB_RECURSE FORMATION_SHELL_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.sh
     ${PROJECT_SOURCE_DIR}/scripts/*.sh ${PROJECT_SOURCE_DIR}/.ci/run)
add_test(NAME shell_scripts_parse COMMAND bash -c "for f in \"$@\"; do e=$(bash -n \"$f\" 2>&1); [[ -z $e ]] || { echo \"$e\"; exit 1; }; done" parse
         ${FORMATION_SHELL_SCRIPTS})

# ---- docs/INTERFACES.md's key tables, generated from the field tables (formation/fields.hpp) ----
# Regenerate: build/tests/formation_key_tables --write docs/INTERFACES.md. The second test checks
# that a changed cell is found.
add_executable(formation_key_tables docs/key_tables.cpp)
target_link_libraries(formation_key_tables PRIVATE formation::formation formation_sim_core formation_warnings)
add_test(NAME docs_key_tables COMMAND formation_key_tables --check ${PROJECT_SOURCE_DIR}/docs/INTERFACES.md)
add_test(NAME docs_key_tables_detects_change COMMAND bash -c
  "sed 's/switching gain, eq. 13 |/switching gain, eq. 14 |/' \"$1\" > \"$2\" && ! cmp -s \"$1\" \"$2\" && ! \"$0\" --check \"$2\""
  $<TARGET_FILE:formation_key_tables> ${PROJECT_SOURCE_DIR}/docs/INTERFACES.md ${CMAKE_CURRENT_BINARY_DIR}/key_tables_changed.txt)
set_tests_properties(docs_key_tables docs_key_tables_detects_change PROPERTIES LABELS docs TIMEOUT 60)

# ---- the documentation's links: every relative link, #anchor and section reference resolves ----
# No build needed, no network. docs_links_self_test plants broken links in a scratch tree and
# checks that the checker finds each of them (and nothing else).
add_test(NAME docs_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_links.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs_links_self_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_links.py --self-test)
set_tests_properties(docs_links docs_links_self_test PROPERTIES LABELS docs TIMEOUT 60)

# ---- docs/cli.md's table of every output column and its unit, against what formation_sim writes ----
if(TARGET formation_sim)
  add_test(NAME docs_output_units
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_units.py $<TARGET_FILE:formation_sim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_output_units PROPERTIES LABELS docs TIMEOUT 120)
endif()

# ---- docs/start_cpp.md as a reader runs it: the library installed, the page's project built, its output ----
add_test(NAME docs_start_cpp
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_start_cpp.py ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/docs_start_cpp)
set_tests_properties(docs_start_cpp PROPERTIES LABELS docs TIMEOUT 900)
