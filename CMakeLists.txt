cmake_minimum_required(VERSION 3.25)
project(TurntableStudio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TT_WERROR "Treat warnings in our own code as errors" OFF)
option(TT_BUILD_TESTS "Build the test suite" ON)
option(TT_BUILD_BENCH "Build the micro-benchmarks" ON)
option(TT_FUZZ "Build the libFuzzer targets of fuzz/ (clang++ only)" OFF)
set(TT_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of real data from outside the project (CMU mocap, MakeHuman, glTF samples)")

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Release with assertions: keep assert() on everywhere (internal invariants, ARCHITECTURE.md).
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-DNDEBUG" "" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
string(REPLACE "-DNDEBUG" "" CMAKE_C_FLAGS_RELWITHDEBINFO "${CMAKE_C_FLAGS_RELWITHDEBINFO}")

# Sanitizers for every target (./turntable test --sanitize / --tsan), e.g. "address,undefined".
# UBSan findings abort, so a finding fails its test instead of scrolling past.
set(TT_SANITIZE "" CACHE STRING "Sanitizers applied to every target (address,undefined or thread)")
if(TT_SANITIZE)
  add_compile_options(-fsanitize=${TT_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TT_SANITIZE})
  if(TT_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=all)
    add_link_options(-fno-sanitize-recover=all)
  endif()
endif()

# Warnings apply to our own targets only (tt_warnings), never to generated/third-party code.
# -Werror comes through a response file whose content follows TT_WERROR: switching it (CI=true
# against a plain build) changes no compile command, so nothing is rebuilt; what is compiled
# after the switch is compiled under the new setting (a fresh CI clone compiles everything).
add_library(tt_warnings INTERFACE)
set(_werror_rsp "${CMAKE_BINARY_DIR}/werror.rsp")
if(TT_WERROR)
  file(CONFIGURE OUTPUT "${_werror_rsp}" CONTENT "-Werror\n")
else()
  file(CONFIGURE OUTPUT "${_werror_rsp}" CONTENT "\n")
endif()
target_compile_options(tt_warnings INTERFACE -Wall -Wextra "@${_werror_rsp}")
# Fuzzing: every library gets coverage instrumentation, ASan and UBSan; the targets add libFuzzer.
if(TT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/third_party/cmake")
add_subdirectory(third_party)
add_subdirectory(shaders)
add_subdirectory(assets)
add_subdirectory(core)
add_subdirectory(ui)
add_subdirectory(app)
if(TT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TT_FUZZ)
  add_subdirectory(fuzz)
endif()
