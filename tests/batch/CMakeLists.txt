# formation_sim batch / merge: end-to-end tests on small batches of a short scenario
# (tests/batch/small.yaml, slow.yaml, tiny_scenario.yaml) and the bad batch files in bad/.
# Each test runs tests/batch/batch_test.sh CASE in its own work folder. The statistics are
# unit-tested in tests/test_batch_stats.cpp.
set(BATCH_TEST ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh)

foreach(case jobs shards slurm slurm_gapped slurm_resubmit slurm_header parallel resume interrupt records_missing traces traces_npy kill_at_rename merge_errors merge_fields
             jitter_ground concurrent_traces series_identity network_shards)
  add_test(NAME batch_${case}
    COMMAND bash ${BATCH_TEST} ${case} $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_${case})
  set_tests_properties(batch_${case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

if(FORMATION_TEST_CONTROLLERS)  # a test build's pd_test in a batch
  add_test(NAME batch_test_controller
    COMMAND bash ${BATCH_TEST} test_controller $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_test_controller)
  set_tests_properties(batch_test_controller PROPERTIES TIMEOUT 300)
endif()

# One test per bad batch file; each states its expected place and message on its first line.
file(GLOB BATCH_BAD_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad/*.yaml)
foreach(file ${BATCH_BAD_FILES})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME batch_bad_${name}
    COMMAND bash ${BATCH_TEST} bad $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_bad_${name} ${name})
  set_tests_properties(batch_bad_${name} PROPERTIES TIMEOUT 60)
endforeach()

foreach(spec 0/3 4/3 2 1/0 x/3)
  string(REPLACE "/" "_of_" tag ${spec})
  add_test(NAME batch_bad_shard_${tag}
    COMMAND bash ${BATCH_TEST} bad_shard $<TARGET_FILE:formation_sim> ${CMAKE_CURRENT_BINARY_DIR}/work_bad_shard_${tag} ${spec})
  set_tests_properties(batch_bad_shard_${tag} PROPERTIES TIMEOUT 60)
endforeach()
