file(GLOB _src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(turntable ${_src})
target_include_directories(turntable PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(turntable PRIVATE tt_pipeline tt_calib tt_ui CLI11::CLI11 tt_warnings)
target_compile_definitions(turntable PRIVATE TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             TT_SHARED_DATA_DEFAULT="${TT_SHARED_DATA}")
