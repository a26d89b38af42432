# The Python module `formation`: a package folder with the pybind11 extension `_core` beside
# its pure-Python part. In the build tree it is assembled in ${CMAKE_BINARY_DIR}/python, so
#   PYTHONPATH=build/python /usr/bin/python3 -c "import formation"
# works after `cmake --build build --target formation_python`.

set(FORMATION_PY_DIR ${CMAKE_BINARY_DIR}/python/formation)
# NO_EXTRAS: no LTO (a serial link of minutes on a shared 2-core machine, and nothing to gain:
# the hot loops are inlined within each translation unit).
pybind11_add_module(formation_python_core MODULE NO_EXTRAS
  src/module.cpp src/library.cpp src/controllers.cpp src/program.cpp src/program_support.cpp
  src/program_scenario.cpp src/program_results.cpp src/program_batch.cpp src/fly.cpp src/tune.cpp)
set_target_properties(formation_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FORMATION_PY_DIR})
# The program's code: src/'s formation_sim_core, compiled position-independent for this module too.
target_link_libraries(formation_python_core PRIVATE formation_sim_core formation_warnings)
# formation.__version__: the project's version, the one source (setup.py reads it here too).
target_compile_definitions(formation_python_core PRIVATE FORMATION_PYTHON_VERSION="${PROJECT_VERSION}")

# The pure-Python part, copied next to the extension on every build.
file(GLOB FORMATION_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/formation/*.py)
set(FORMATION_PY_COPIES "")
foreach(f ${FORMATION_PY_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${FORMATION_PY_DIR}/${n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${FORMATION_PY_DIR}/${n}
    DEPENDS ${f} VERBATIM)
  list(APPEND FORMATION_PY_COPIES ${FORMATION_PY_DIR}/${n})
endforeach()
# py.typed (PEP 561) and the type stubs of the compiled part, made from the built module by
# make_stubs.py so that they always match it.
add_custom_command(OUTPUT ${FORMATION_PY_DIR}/py.typed
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/formation/py.typed ${FORMATION_PY_DIR}/py.typed
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/formation/py.typed VERBATIM)
add_custom_command(OUTPUT ${FORMATION_PY_DIR}/_core.pyi
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
          ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py ${FORMATION_PY_DIR}/_core.pyi
  DEPENDS formation_python_core ${FORMATION_PY_COPIES} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py
  COMMENT "Type stubs of the Python module (formation/_core.pyi)" VERBATIM)
# The flight viewer of formation.view and Result.show: scripts/flight_view.py as
# formation/_flight_view.py, the template and licence comment of share/formation/viewer/ and
# three.js (when found: FORMATION_THREE_JS, src/CMakeLists.txt) in formation/viewer_files/.
set(_formation_viewer_src ${PROJECT_SOURCE_DIR}/share/formation/viewer)
set(FORMATION_VIEWER_COPIES ${FORMATION_PY_DIR}/_flight_view.py)
add_custom_command(OUTPUT ${FORMATION_PY_DIR}/_flight_view.py
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/scripts/flight_view.py ${FORMATION_PY_DIR}/_flight_view.py
  DEPENDS ${PROJECT_SOURCE_DIR}/scripts/flight_view.py VERBATIM)
set(FORMATION_VIEWER_FILES ${_formation_viewer_src}/viewer.html ${_formation_viewer_src}/three-license.js)
if(EXISTS "${FORMATION_THREE_JS}")
  list(APPEND FORMATION_VIEWER_FILES ${FORMATION_THREE_JS})
endif()
foreach(f ${FORMATION_VIEWER_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${FORMATION_PY_DIR}/viewer_files/${n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${FORMATION_PY_DIR}/viewer_files/${n}
    DEPENDS ${f} VERBATIM)
  list(APPEND FORMATION_VIEWER_COPIES ${FORMATION_PY_DIR}/viewer_files/${n})
endforeach()
add_custom_target(formation_python ALL
  DEPENDS formation_python_core ${FORMATION_PY_COPIES} ${FORMATION_PY_DIR}/py.typed ${FORMATION_PY_DIR}/_core.pyi
          ${FORMATION_VIEWER_COPIES})

# Install: <prefix>/lib/pythonX.Y/dist-packages/formation for a Debian interpreter (on its
# sys.path for the prefixes /usr/local and /usr), site-packages otherwise.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
  OUTPUT_VARIABLE _formation_site OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _formation_site)
  set(_formation_site site-packages)
endif()
set(FORMATION_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${_formation_site}"
  CACHE STRING "Where `cmake --install` puts the Python package formation (relative to the prefix)")
# A dist-info beside the package, so that importlib.metadata (and pip list, pip uninstall) know
# the installed distribution as they know one pip installed; in the build tree too, where
# importlib.metadata finds it with PYTHONPATH=build/python.
set(FORMATION_DIST_INFO formation-${PROJECT_VERSION}.dist-info)
set(FORMATION_DIST_INFO_DIR ${CMAKE_BINARY_DIR}/python/${FORMATION_DIST_INFO})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/METADATA.in ${FORMATION_DIST_INFO_DIR}/METADATA @ONLY)
file(WRITE ${FORMATION_DIST_INFO_DIR}/INSTALLER "cmake\n")
file(WRITE ${FORMATION_DIST_INFO_DIR}/top_level.txt "formation\n")
set(_formation_record "")
foreach(f ${FORMATION_PY_FILES})
  get_filename_component(n ${f} NAME)
  string(APPEND _formation_record "formation/${n},,\n")
endforeach()
string(APPEND _formation_record "formation/$<TARGET_FILE_NAME:formation_python_core>,,\nformation/_core.pyi,,\nformation/py.typed,,\n")
string(APPEND _formation_record "formation/_flight_view.py,,\n")
foreach(f ${FORMATION_VIEWER_FILES})
  get_filename_component(n ${f} NAME)
  string(APPEND _formation_record "formation/viewer_files/${n},,\n")
endforeach()
foreach(n METADATA INSTALLER top_level.txt RECORD)
  string(APPEND _formation_record "${FORMATION_DIST_INFO}/${n},,\n")
endforeach()
file(GENERATE OUTPUT ${FORMATION_DIST_INFO_DIR}/RECORD CONTENT "${_formation_record}")
if(FORMATION_INSTALL)
  # Installed when it was built (target formation_python: the extension and its stubs), all of
  # it or nothing: a build of formation_sim alone (the README's first command) installs the
  # headers, the CMake package and the program, and says the module was left out.
  set(_formation_py_dest "\${CMAKE_INSTALL_PREFIX}/${FORMATION_PYTHON_INSTALL_DIR}")
  set(_formation_py_files "")
  foreach(f ${FORMATION_PY_FILES} ${FORMATION_PY_DIR}/py.typed ${FORMATION_PY_DIR}/_core.pyi ${FORMATION_PY_DIR}/_flight_view.py)
    string(APPEND _formation_py_files " \"${f}\"")
  endforeach()
  set(_formation_viewer_files "")
  foreach(f ${FORMATION_VIEWER_FILES})
    string(APPEND _formation_viewer_files " \"${f}\"")
  endforeach()
  set(_formation_dist_files "")
  foreach(n METADATA INSTALLER top_level.txt RECORD)
    string(APPEND _formation_dist_files " \"${FORMATION_DIST_INFO_DIR}/${n}\"")
  endforeach()
  install(CODE "
if(EXISTS \"$<TARGET_FILE:formation_python_core>\" AND EXISTS \"${FORMATION_PY_DIR}/_core.pyi\")
  file(INSTALL DESTINATION \"${_formation_py_dest}/formation\" TYPE MODULE FILES \"$<TARGET_FILE:formation_python_core>\")
  file(INSTALL DESTINATION \"${_formation_py_dest}/formation\" TYPE FILE FILES ${_formation_py_files})
  file(INSTALL DESTINATION \"${_formation_py_dest}/formation/viewer_files\" TYPE FILE FILES ${_formation_viewer_files})
  file(INSTALL DESTINATION \"${_formation_py_dest}/${FORMATION_DIST_INFO}\" TYPE FILE FILES ${_formation_dist_files})
else()
  message(STATUS \"formation: the Python module was not built, so it is not installed (cmake --build <build> --target formation_python, then install again)\")
endif()")
endif()
message(STATUS "formation: Python package installs to <prefix>/${FORMATION_PYTHON_INSTALL_DIR}/formation")

# ---- pytest, run by ctest with the same interpreter (skipped with a message without pytest)
if(FORMATION_BUILD_TESTS)
  file(GLOB FORMATION_PY_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(t ${FORMATION_PY_TESTS})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME python_${n}
      COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/run_pytest.py ${t}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${n} PROPERTIES
      LABELS python TIMEOUT 600 SKIP_RETURN_CODE 77
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FORMATION_SIM=$<TARGET_FILE:formation_sim>;FORMATION_SOURCE_DIR=${PROJECT_SOURCE_DIR};FORMATION_TEST_WORK=${CMAKE_CURRENT_BINARY_DIR}/pytest_work/${n}")
  endforeach()
endif()

# ---- the installed package imports and runs (from the prefix alone) ---------------------------
if(FORMATION_BUILD_TESTS AND FORMATION_INSTALL)
  add_test(NAME python_install
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_test
      -DPACKAGE_DIR=${FORMATION_PYTHON_INSTALL_DIR} -DPYTHON=${Python_EXECUTABLE}
      -DSCENARIO=${PROJECT_SOURCE_DIR}/config/scenario1.yaml
      -P ${PROJECT_SOURCE_DIR}/tests/python/install_test.cmake)
  set_tests_properties(python_install PROPERTIES LABELS python TIMEOUT 120)
endif()

# ---- pip install into a fresh venv, then import from another folder ---------------------------
# (It builds the module again through setup.py: with ccache, mostly cache hits of this build.)
if(FORMATION_BUILD_TESTS)
  add_test(NAME python_pip_install
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/pip_install_test.py
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip_install_test $<TARGET_FILE:formation_sim>)
  set_tests_properties(python_pip_install PROPERTIES LABELS "python;pip" TIMEOUT 1800 SKIP_RETURN_CODE 77)
endif()

# ---- setup.py under an interpreter without `wheel`: the cause and the fix in one line -----------
if(FORMATION_BUILD_TESTS)
  add_test(NAME python_setup_without_wheel
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/setup_without_wheel_test.py
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/setup_without_wheel_test)
  set_tests_properties(python_setup_without_wheel PROPERTIES LABELS "python;pip" TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
