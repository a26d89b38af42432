# Builds and runs tests/consumer/project against this checkout.
#   MODE=install:      configure + install formation into a prefix, then find_package() it
#   MODE=subdirectory: add_subdirectory() of the checkout
#   MODE=readme:       README.md's C++ commands in a fresh build folder: the program-only build
#                      (`cmake -S . -B build && cmake --build build --target formation_sim`),
#                      `cmake --install build --prefix PREFIX`, then find_package() from PREFIX;
#                      the install has the headers, the package and formation_sim (it runs),
#                      and not the Python module, which was not built
# Variables: SOURCE_DIR (the checkout), WORK_DIR (scratch), MODE, CXX (compiler).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(project_dir ${SOURCE_DIR}/tests/consumer/project)

function(run)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

if(MODE STREQUAL "readme")
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build)
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/build --target formation_sim)
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${WORK_DIR}/prefix
    WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install after the program-only build failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
  foreach(f include/formation/formation.hpp share/formation/cmake/formationConfig.cmake bin/formation_sim)
    if(NOT EXISTS ${WORK_DIR}/prefix/${f})
      message(FATAL_ERROR "${f} was not installed")
    endif()
  endforeach()
  file(GLOB_RECURSE python_files ${WORK_DIR}/prefix/*.py ${WORK_DIR}/prefix/*.so ${WORK_DIR}/prefix/*METADATA)
  if(python_files)
    message(FATAL_ERROR "the Python module was not built, yet the install has: ${python_files}")
  endif()
  if(EXISTS ${WORK_DIR}/build/python AND NOT out MATCHES "the Python module was not built")
    message(FATAL_ERROR "the install did not say that the Python module was left out:\n${out}")
  endif()
  run(${WORK_DIR}/prefix/bin/formation_sim --version)
  run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/consumer-build -DCMAKE_CXX_COMPILER=${CXX}
      -DFORMATION_CONSUMER_MODE=install -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
elseif(MODE STREQUAL "install")
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/formation-build -DCMAKE_CXX_COMPILER=${CXX}
      -DFORMATION_BUILD_TESTS=OFF -DFORMATION_BUILD_APPS=OFF -DFORMATION_BUILD_BENCHMARKS=OFF
      -DFORMATION_INSTALL=ON -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
  run(${CMAKE_COMMAND} --install ${WORK_DIR}/formation-build)
  if(NOT EXISTS ${WORK_DIR}/prefix/include/formation/formation.hpp)
    message(FATAL_ERROR "headers were not installed")
  endif()
  run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/consumer-build -DCMAKE_CXX_COMPILER=${CXX}
      -DFORMATION_CONSUMER_MODE=install -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
else()
  run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/consumer-build -DCMAKE_CXX_COMPILER=${CXX}
      -DFORMATION_CONSUMER_MODE=subdirectory -DFORMATION_SOURCE_DIR=${SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release)
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer-build)
run(${WORK_DIR}/consumer-build/consumer)
