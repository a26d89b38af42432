# The program's non-template code: scenario loading, the runner, CSV writing. yaml-cpp stays here.
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
file(GLOB FORMATION_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(formation_sim_core STATIC ${FORMATION_SIM_SOURCES})
target_include_directories(formation_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(formation_sim_core PUBLIC formation::formation yaml-cpp Threads::Threads PRIVATE formation_warnings)
