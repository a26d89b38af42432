# A downstream project, as a user writes it: either find_package() of the installed package
# or add_subdirectory() of a checkout. Both must give formation::formation.
cmake_minimum_required(VERSION 3.16)
project(formation_consumer LANGUAGES CXX)
set(FORMATION_CONSUMER_MODE "install" CACHE STRING "install | subdirectory")
if(FORMATION_CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory(${FORMATION_SOURCE_DIR} formation)
else()
  find_package(formation 0.1 CONFIG REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE formation::formation)
