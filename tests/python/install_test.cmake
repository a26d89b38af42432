# `cmake --install` into a scratch prefix, then `import formation` from there only (the build
# tree is not on the path) and one short run.
#   cmake -DBUILD_DIR=... -DPREFIX=... -DPACKAGE_DIR=lib/pythonX.Y/dist-packages -DPYTHON=... -DSCENARIO=... -P install_test.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}): ${err}")
endif()
if(NOT EXISTS ${PREFIX}/${PACKAGE_DIR}/formation/__init__.py)
  message(FATAL_ERROR "the package is not in ${PREFIX}/${PACKAGE_DIR}/formation")
endif()
set(code "import formation, sys\nassert formation.__file__.startswith(sys.argv[1]), formation.__file__\nsc = formation.load_scenario(sys.argv[2])\nsc.duration = 3.0\nprint(formation.__file__, formation.run(sc).summary['rmse'][0])")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PREFIX}/${PACKAGE_DIR} ${PYTHON} -c "${code}" ${PREFIX} ${SCENARIO}
  WORKING_DIRECTORY ${PREFIX} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import formation from the install failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
