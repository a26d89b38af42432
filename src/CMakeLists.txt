# The program's non-template code: scenario loading, the runner, CSV writing. yaml-cpp stays here.
# Its headers in layers, each including only those before it (no arrow back up):
#   text, diagnostics (InputError, Warning), npy, yaml_reader, series_file,
#   scenario (the in-memory scenario, its loader scenario.cpp and echo scenario_echo.cpp, the models it describes;
#   scenario_safety: the safety filter's keys; scenario_network: the network's, coupling's and faults' keys),
#   clearance, run (a run's samples and metrics), separation, run_recorder, formation_network (what each UAV
#   of a formation flown together knows: the network, coupling and faults in a run), safety_neighbours (what
#   the safety filter of each UAV flown together avoids),
#   simulation (the runner), output (the writers), flight_view (--view's page), budget (the estimate and the budget),
#   options (what the commands share), batch (batch.cpp, batch_folder.cpp, batch_run.cpp, batch_merge.cpp), tune (the
#   NLopt gain search over batch Monte Carlos), cli. tests/scripts/test_layers.sh checks it.
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
file(GLOB FORMATION_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(formation_sim_core STATIC ${FORMATION_SIM_SOURCES})
target_include_directories(formation_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# formation_sim --view: the viewer's template and three.js as byte arrays in a generated source
# (cmake/embed_viewer.cmake, src/flight_view.cpp). Without three.js the program builds and
# --view refuses with one line.
set(FORMATION_THREE_JS /usr/share/javascript/three/three.min.js CACHE FILEPATH
  "three.js, its classic-script build, that formation_sim --view inlines (Debian: libjs-three)")
set(_formation_viewer ${CMAKE_CURRENT_SOURCE_DIR}/../share/formation/viewer)
if(EXISTS "${FORMATION_THREE_JS}")
  set(_formation_three ${FORMATION_THREE_JS})
else()
  set(_formation_three "")
  message(STATUS "formation: no three.js at ${FORMATION_THREE_JS} (Debian: libjs-three): formation_sim --view will refuse")
endif()
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${_formation_viewer}/viewer.html -DLICENSE=${_formation_viewer}/three-license.js
          -DTHREE=${_formation_three} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/../cmake/embed_viewer.cmake
  DEPENDS ${_formation_viewer}/viewer.html ${_formation_viewer}/three-license.js ${_formation_three}
          ${CMAKE_CURRENT_SOURCE_DIR}/../cmake/embed_viewer.cmake
  COMMENT "Embedding the viewer and three.js (formation_sim --view)" VERBATIM)
target_sources(formation_sim_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
target_link_libraries(formation_sim_core PUBLIC formation::formation yaml-cpp Threads::Threads PRIVATE formation_warnings)
# Position-independent, so that the Python module links this same library into its shared object
# (one compile of the program's code for the program and the module). -fno-semantic-interposition:
# no function here is meant to be interposed, so the compiler inlines and optimises as it does
# without -fPIC (formation_sim's outputs are byte-identical either way).
set_target_properties(formation_sim_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(formation_sim_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)
# formation_sim tune (src/tune.cpp) searches with NLopt (Debian: libnlopt-cxx-dev). Without it the
# program builds and `tune` refuses with one line; -DFORMATION_REQUIRE_NLOPT=ON (as CI gives)
# makes a missing NLopt a configure error.
option(FORMATION_REQUIRE_NLOPT "Fail the configure when NLopt (formation_sim tune) is not found" OFF)
find_package(NLopt QUIET)
set(_formation_nlopt "")
if(TARGET NLopt::nlopt_cxx)
  set(_formation_nlopt NLopt::nlopt_cxx)
elseif(TARGET NLopt::nlopt)
  set(_formation_nlopt NLopt::nlopt)
endif()
if(_formation_nlopt)
  target_link_libraries(formation_sim_core PRIVATE ${_formation_nlopt})
  target_compile_definitions(formation_sim_core PRIVATE FORMATION_HAVE_NLOPT)
  set(FORMATION_TUNE_AVAILABLE ON CACHE INTERNAL "formation_sim tune is built with NLopt (its tests run)")
elseif(FORMATION_REQUIRE_NLOPT)
  message(FATAL_ERROR "formation: NLopt not found (apt-get install libnlopt-cxx-dev, or bash scripts/install_deps.sh)")
else()
  set(FORMATION_TUNE_AVAILABLE OFF CACHE INTERNAL "formation_sim tune is built with NLopt (its tests run)")
  message(STATUS "formation: NLopt not found: formation_sim tune will refuse "
                 "(apt-get install libnlopt-cxx-dev, or bash scripts/install_deps.sh)")
endif()
