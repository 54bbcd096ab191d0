# One test executable per folder of tests/ (mirroring core/ rooms), linking that room's
# library (tests/app and others without a room link the whole pipeline and UI).
find_package(GTest REQUIRED)
include(GoogleTest)
# Where tests/test_support.hpp finds the sources, the shared data, the CLI and its output folder.
function(tt_test_paths target)
  target_compile_definitions(${target} PRIVATE
    TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TT_SHARED_DATA_DEFAULT="${TT_SHARED_DATA}"
    TT_TURNTABLE_EXE="$<TARGET_FILE:turntable>"
    TT_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test_output")
endfunction()

file(GLOB _dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(d ${_dirs})
  if(NOT IS_DIRECTORY "${d}")
    continue()
  endif()
  get_filename_component(room "${d}" NAME)
  file(GLOB _src CONFIGURE_DEPENDS "${d}/*.cpp")
  if(NOT _src)
    continue()
  endif()
  add_executable(test_${room} ${_src})
  target_include_directories(test_${room} PRIVATE "${PROJECT_SOURCE_DIR}")
  if(TARGET tt_${room} AND NOT room STREQUAL "ui")
    target_link_libraries(test_${room} PRIVATE tt_${room})
  else()
    target_link_libraries(test_${room} PRIVATE tt_pipeline tt_ui tt_calib)
    add_dependencies(test_${room} turntable)
  endif()
  if(room STREQUAL "fuzz")  # the fuzz targets' readers, replayed on their kept inputs
    file(GLOB _feeds CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/fuzz/*_fuzz.cpp")
    target_sources(test_fuzz PRIVATE ${_feeds})
    target_compile_definitions(test_fuzz PRIVATE TT_FUZZ_NO_MAIN
                               TT_FUZZ_TINY_ASF="${PROJECT_SOURCE_DIR}/fuzz/corpus/asf/tiny.asf")
  endif()
  target_link_libraries(test_${room} PRIVATE GTest::gtest GTest::gtest_main GTest::gmock tt_warnings)
  tt_test_paths(test_${room})
  gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${room})
endforeach()

# ThreadSanitizer (./turntable test --tsan): the job context's and the studio job runner's tests
# in one small executable, without GL or the pipeline. Not the TBB pool's tests: Debian's libtbb
# is not instrumented, so TSan misses its joins and reports every loop's results (docs/reliability.md).
if(TT_SANITIZE MATCHES "thread")
  add_executable(test_threads util/job_test.cpp ui/job_runner_test.cpp "${PROJECT_SOURCE_DIR}/ui/job_runner.cpp"
                              "${PROJECT_SOURCE_DIR}/ui/time_left.cpp")
  target_include_directories(test_threads PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_threads PRIVATE tt_util GTest::gtest GTest::gtest_main tt_warnings)
  tt_test_paths(test_threads)
  gtest_discover_tests(test_threads DISCOVERY_TIMEOUT 60 PROPERTIES LABELS threads)
endif()
