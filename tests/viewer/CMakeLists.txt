# The flight viewer (ctest label "viewer"): formation_sim --view and scripts/flight_view.py
# make the same page; --view changes no other output; bad input; and the page in headless
# Chromium (positions against states.csv, controller switch, console, screenshot; skipped
# without Chromium). Run them with: ctest --test-dir BUILD -L viewer
find_program(FORMATION_BASH bash)
if(NOT FORMATION_BASH)
  return()
endif()
function(viewer_test name)
  add_test(NAME viewer_${name}
    COMMAND ${FORMATION_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_tests.sh ${ARGN}
            --sim $<TARGET_FILE:formation_sim> --work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
endfunction()
set(_missions ${PROJECT_SOURCE_DIR}/config/missions)
set(_five ${CMAKE_CURRENT_SOURCE_DIR}/../scripts/five_uavs.yaml)
viewer_test(same_page_mission same ${_missions}/bridge_inspection.yaml)
viewer_test(same_page_npy same ${_five} npy)
viewer_test(npy_data npy ${_five})
viewer_test(unchanged_outputs unchanged ${_missions}/bridge_inspection_downwash.yaml)
viewer_test(batch_run batch ${CMAKE_CURRENT_SOURCE_DIR}/../batch/small.yaml)
viewer_test(bad_input bad ${_five})
viewer_test(animate animate ${_five})
# In the browser: the bridge mission (6 controllers, 3 UAVs, scene boxes) and the five UAVs.
# CI runs it on 2 loaded cores: every step has a timeout (browser_check.py --timeout).
viewer_test(browser_mission browser ${_missions}/bridge_inspection.yaml --timeout 120)
viewer_test(browser_five_uavs browser ${_five} --timeout 120 --times 8)
set_tests_properties(viewer_same_page_mission viewer_same_page_npy viewer_npy_data viewer_unchanged_outputs
  viewer_batch_run viewer_bad_input viewer_animate PROPERTIES LABELS viewer TIMEOUT 180 SKIP_RETURN_CODE 77)
set_tests_properties(viewer_browser_mission viewer_browser_five_uavs PROPERTIES LABELS "viewer;browser"
  TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
