# One test executable per folder of tests/ (mirroring core/ rooms), linking that room's
# library (tests/app and others without a room link the whole pipeline and UI).
find_package(GTest REQUIRED)
include(GoogleTest)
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
  target_link_libraries(test_${room} PRIVATE GTest::gtest GTest::gtest_main GTest::gmock tt_warnings)
  target_compile_definitions(test_${room} PRIVATE
    TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TT_SHARED_DATA_DEFAULT="${TT_SHARED_DATA}"
    TT_TURNTABLE_EXE="$<TARGET_FILE:turntable>"
    TT_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test_output")
  gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60)
endforeach()
