cmake_minimum_required(VERSION 3.22)
project(lakewatch VERSION 0.1.0 LANGUAGES CXX)

# websocketpp (used by the server) does not compile as C++20.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LAKEWATCH_WERROR "Treat warnings as errors" ON)
option(LAKEWATCH_NATIVE_V3 "Compile for x86-64-v3 (AVX2+FMA): Eigen vectorizes through it" ON)
option(LAKEWATCH_SANITIZE "Build with ASan+UBSan" OFF)
option(LAKEWATCH_TESTS "Build the tests" ON)
option(LAKEWATCH_BENCH "Build the benchmarks" ON)
option(LAKEWATCH_FUZZ "Build the fuzz targets with libFuzzer (clang; make fuzz)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# No silent fused multiply-adds: results (and the golden determinism fingerprint) are then
# the same at every optimization level and under the sanitizers.
add_compile_options(-ffp-contract=off)
if(LAKEWATCH_WERROR)
  add_compile_options(-Werror)
endif()
if(LAKEWATCH_NATIVE_V3 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v3)
endif()
if(LAKEWATCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LAKEWATCH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# Where the built-in maps live when no LAKEWATCH_MAPS_DIR is set.
set(LAKEWATCH_MAPS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/maps" CACHE PATH "Built-in maps folder")
# Where the bundled trained policies live when no LAKEWATCH_POLICIES_DIR is set.
set(LAKEWATCH_POLICIES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/policies" CACHE PATH "Bundled policies folder")
set(LAKEWATCH_CONFIGS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/configs" CACHE PATH "Configs folder")

add_subdirectory(engine)
add_subdirectory(server)
if(LAKEWATCH_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(experiments)
elseif(LAKEWATCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(LAKEWATCH_BENCH)
  add_subdirectory(bench)
endif()
