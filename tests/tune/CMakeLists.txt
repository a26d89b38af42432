# formation_sim tune: end-to-end tests on a tune whose answer is known (tests/tune/offset.yaml)
# and the bad tune files in bad/. Each test runs tests/tune/tune_test.sh CASE in its own work
# folder. Not built without NLopt (the command refuses there).
set(TUNE_TEST ${CMAKE_CURRENT_SOURCE_DIR}/tune_test.sh)

foreach(case optimum jobs resume reload budget usage no_matplotlib algorithms)
  add_test(NAME tune_${case}
    COMMAND bash ${TUNE_TEST} ${case} $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_${case})
  set_tests_properties(tune_${case} PROPERTIES LABELS "cli;tune" TIMEOUT 900 SKIP_RETURN_CODE 77)  # the sanitizer build too
endforeach()

# One test per bad tune file; each states its expected place and message on its first line.
file(GLOB TUNE_BAD_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad/*.yaml)
foreach(file ${TUNE_BAD_FILES})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME tune_bad_${name}
    COMMAND bash ${TUNE_TEST} bad $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_bad_${name} ${name})
  set_tests_properties(tune_bad_${name} PROPERTIES LABELS "cli;tune" TIMEOUT 60)
endforeach()
