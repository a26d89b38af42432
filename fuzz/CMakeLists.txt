# libFuzzer targets for the scenario and batch loaders (clang only). The top level compiles
# everything of this build folder with -fsanitize=fuzzer-no-link,address,undefined; the targets
# link libFuzzer's main. Configure a build folder of their own:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DFORMATION_BUILD_FUZZERS=ON \
#         -DFORMATION_BUILD_TESTS=OFF -DFORMATION_BUILD_BENCHMARKS=OFF
# and run them with fuzz/run_fuzz.sh (see fuzz/README.md).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FORMATION_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
foreach(target fuzz_scenario fuzz_batch fuzz_merge fuzz_series)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE formation_sim_core)
endforeach()
