# Command-line tests of formation_sim (ctest label "cli"): one ctest test per case of
# cli_tests.sh; the test files in bad/, scenarios/, warn/ and diverge/ are picked up by name
# (a new file there is a new test; its leading comments say what to expect, see cli_tests.sh).
# Run them with: ctest --test-dir BUILD -L cli
find_program(FORMATION_BASH bash)
if(NOT FORMATION_BASH)
  message(STATUS "formation: bash not found, the command-line tests are not registered")
  return()
endif()

# Compares a summary.csv with its golden within a tolerance (the golden tests).
add_executable(compare_summary compare_summary.cpp)
target_compile_features(compare_summary PRIVATE cxx_std_17)
target_link_libraries(compare_summary PRIVATE formation_warnings)

set(CLI_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh)
set(CLI_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# cli_test(NAME CASE [ARG...]): registers the ctest test cli_NAME running one case.
function(cli_test name)
  add_test(NAME cli_${name}
    COMMAND ${FORMATION_BASH} ${CLI_DRIVER}
      --sim $<TARGET_FILE:formation_sim> --compare $<TARGET_FILE:compare_summary>
      --work ${CMAKE_CURRENT_BINARY_DIR}/work/${name}
      ${ARGN})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli TIMEOUT 60 SKIP_RETURN_CODE 77)
endfunction()

# stem(VAR FILE): the file name without folder and extension.
macro(stem var file)
  get_filename_component(${var} ${file} NAME_WE)
endmacro()

# ---- options and usage ---------------------------------------------------------------------
set(CLI_SCENARIO ${CLI_DIR}/scenarios/spiral_step.yaml)
if(FORMATION_TEST_CONTROLLERS)
  # A test build: --help and the refusal list the test controllers after the library's six, and
  # pd_test flies from a scenario file (tests/controllers/formation_test_controllers.hpp).
  cli_test(help help pd_test)
  cli_test(test_controller test_controller ${CLI_SCENARIO})
else()
  cli_test(help help)
endif()
cli_test(version version)
cli_test(quiet quiet ${CLI_SCENARIO})
cli_test(default_out default_out ${CLI_DIR}/scenarios/waypoints_rectangle.yaml)
cli_test(controllers_option controllers ${CLI_SCENARIO})
cli_test(set_option set ${CLI_SCENARIO})
cli_test(notes_verbose notes ${CLI_DIR}/physical/physical_plant.yaml)
cli_test(threads_determinism threads ${CLI_SCENARIO})
cli_test(atomic_writing atomic ${CLI_DIR}/scenarios/harmonic_sine.yaml)
cli_test(atomic_kill_at_rename kill_at_rename ${CLI_DIR}/scenarios/harmonic_sine.yaml)
cli_test(bad_out bad_out ${CLI_SCENARIO})
cli_test(budget budget ${CLI_SCENARIO})
cli_test(streaming streaming ${PROJECT_SOURCE_DIR}/tests/batch/tiny_scenario.yaml)
cli_test(separation_option separation ${CLI_DIR}/scenarios/schedule_takeoff.yaml)
cli_test(clearance clearance ${CLI_DIR}/clearance_pass.yaml)
cli_test(format_npy npy ${CLI_SCENARIO})
cli_test(format_npy_diverge npy_diverge ${CLI_DIR}/diverge/physical_rbf_bsmc.yaml)
cli_test(echo_names echo_names)
cli_test(metrics_finite metrics_finite ${CLI_DIR}/metrics_far_start.yaml)
cli_test(separation_budget separation_budget)
cli_test(downwash downwash ${CLI_DIR}/physical/downwash_stack.yaml)
cli_test(safety_filter safety ${CLI_DIR}/safety/head_on_pair.yaml)
cli_test(staging_namespaces staging_namespaces ${CLI_DIR}/scenarios/harmonic_sine.yaml)
cli_test(write_errors write_errors)

# ---- end to end and the echo round trip, per small scenario ---------------------------------
file(GLOB CLI_SCENARIOS CONFIGURE_DEPENDS ${CLI_DIR}/scenarios/*.yaml)
foreach(f ${CLI_SCENARIOS})
  stem(n ${f})
  cli_test(e2e_${n} e2e ${f})
  cli_test(echo_${n} echo ${f})
endforeach()

# A scenario that reads series files (relative to it): its result does not depend on the thread count.
cli_test(threads_series_replay threads ${CLI_DIR}/scenarios/series_replay.yaml)

# ---- the physical plant: every new key at once, echoed and thread-count independent
file(GLOB CLI_PHYSICAL CONFIGURE_DEPENDS ${CLI_DIR}/physical/*.yaml)
foreach(f ${CLI_PHYSICAL})
  stem(n ${f})
  cli_test(echo_${n} echo ${f})
  cli_test(threads_${n} threads ${f})
endforeach()

# ---- the network, coupling and faults keys: every key echoed, the echo reloading to itself
file(GLOB CLI_NETWORK CONFIGURE_DEPENDS ${CLI_DIR}/network/*.yaml)
foreach(f ${CLI_NETWORK})
  stem(n ${f})
  cli_test(echo_${n} echo ${f})
endforeach()
cli_test(network_echo network_echo ${CLI_DIR}/network/network_keys.yaml)
cli_test(network_run network_run ${CLI_DIR}/network/network_keys.yaml)

# ---- input errors: one file each, and the file-level ones -----------------------------------
file(GLOB CLI_BAD CONFIGURE_DEPENDS ${CLI_DIR}/bad/*.yaml)
foreach(f ${CLI_BAD})
  stem(n ${f})
  cli_test(bad_${n} bad ${f})
endforeach()
foreach(kind missing directory empty blank comments_only unreadable no_argument unknown_option
             option_without_value bad_threads two_scenarios bad_format format_without_value)
  cli_test(file_${kind} file ${kind} ${CLI_SCENARIO})
endforeach()

# ---- warnings and divergence ------------------------------------------------------------------
file(GLOB CLI_WARN CONFIGURE_DEPENDS ${CLI_DIR}/warn/*.yaml)
foreach(f ${CLI_WARN})
  stem(n ${f})
  cli_test(warn_${n} warn ${f})
endforeach()
file(GLOB CLI_DIVERGE CONFIGURE_DEPENDS ${CLI_DIR}/diverge/*.yaml)
foreach(f ${CLI_DIVERGE})
  stem(n ${f})
  cli_test(diverge_${n} diverge ${f})
endforeach()

cli_test(compare_summary compare)

# ---- golden regression: every scenario of config/ (not config/batch/, not config/tune/) ------
# config/NAME.yaml -> tests/golden/config_NAME.{csv,status}; config/SUB/NAME.yaml ->
# tests/golden/SUB_NAME.{csv,status}. scripts/update_goldens.sh uses the same names.
file(GLOB CLI_CONFIG_TOP CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*.yaml)
file(GLOB CLI_CONFIG_SUB CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*/*.yaml)
foreach(f ${CLI_CONFIG_TOP} ${CLI_CONFIG_SUB})
  stem(n ${f})
  get_filename_component(dir ${f} DIRECTORY)
  get_filename_component(sub ${dir} NAME)
  if(sub STREQUAL "batch" OR sub STREQUAL "tune")  # batch files and tune files, not scenarios
    continue()
  endif()
  cli_test(golden_${sub}_${n} golden ${f} ${PROJECT_SOURCE_DIR}/tests/golden/${sub}_${n})
endforeach()

# ---- hostile and huge inputs (tests/cli/hostile/): within a time and memory cap each --------
# hostile_test.sh runs every case under `timeout` and `prlimit --as` (see its header).
set(HOSTILE_DRIVER ${CLI_DIR}/hostile/hostile_test.sh)
function(hostile_test name)
  add_test(NAME hostile_${name}
    COMMAND ${FORMATION_BASH} ${HOSTILE_DRIVER} $<TARGET_FILE:formation_sim>
      ${CMAKE_CURRENT_BINARY_DIR}/work/hostile_${name} ${ARGN})
  set_tests_properties(hostile_${name} PROPERTIES LABELS "cli;hostile" TIMEOUT 60)
endfunction()
file(GLOB CLI_HOSTILE CONFIGURE_DEPENDS ${CLI_DIR}/hostile/*.yaml)
foreach(f ${CLI_HOSTILE})
  stem(n ${f})
  hostile_test(${n} file ${f})
endforeach()
# The loader under hostile series files and values: a 64 MiB line of commas, memory exhausted
# while loading (exit 1, "out of memory"), a NUL byte in a quoted value.
foreach(kind series_comma_line load_out_of_memory nul_in_value)
  hostile_test(${kind} ${kind})
endforeach()
foreach(kind long_name long_batch_name long_grid_key dev_zero fifo huge_file base_dev_zero base_fifo base_huge
             batch_file_fifo grid_1e6 long_name_no_out long_out integer_keys grid_large_base batch_1e8_draws
             boxes_substeps downwash_pairs batch_series_rows)
  hostile_test(${kind} ${kind})
endforeach()
