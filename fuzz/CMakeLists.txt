# libFuzzer targets (./turntable fuzz): TT_FUZZ=ON in a build folder of its own configured with
# clang++. Every library is built with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); each target links only the rooms its reader needs.
add_custom_target(fuzz_all)
function(tt_fuzzer name)
  add_executable(fuzz_${name} ${name}_fuzz.cpp ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE tt_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${name})
endfunction()

tt_fuzzer(capture_json)
target_link_libraries(fuzz_capture_json PRIVATE tt_capture)
tt_fuzzer(asf)
target_link_libraries(fuzz_asf PRIVATE tt_body)
tt_fuzzer(amc)
target_link_libraries(fuzz_amc PRIVATE tt_body)
target_compile_definitions(fuzz_amc PRIVATE TT_FUZZ_TINY_ASF="${PROJECT_SOURCE_DIR}/fuzz/corpus/asf/tiny.asf")
tt_fuzzer(ply)
target_link_libraries(fuzz_ply PRIVATE tt_geometry)
tt_fuzzer(obj)
target_link_libraries(fuzz_obj PRIVATE tt_body)
tt_fuzzer(import_views)
target_link_libraries(fuzz_import_views PRIVATE tt_calib)
tt_fuzzer(opencv_views)
target_link_libraries(fuzz_opencv_views PRIVATE tt_calib)
# The project folder's readers without the whole pipeline library (its stages need GL and more).
tt_fuzzer(project ${PROJECT_SOURCE_DIR}/core/pipeline/project.cpp ${PROJECT_SOURCE_DIR}/core/pipeline/settings.cpp
          ${PROJECT_SOURCE_DIR}/core/pipeline/stage_log.cpp)
target_link_libraries(fuzz_project PRIVATE tt_track tt_texture tt_body)
