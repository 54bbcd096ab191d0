# Small data the program ships (ARCHITECTURE.md "assets/"), embedded into the binary at build
# time like shaders/: each assets/<dir>/<name>.json becomes tt::assets::<dir>_<name>_json in the
# generated header <tt_assets/assets.hpp>, and tt::assets::find("<dir>/<name>.json") looks it up.
file(GLOB_RECURSE _assets CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.json")
set(_gen "${CMAKE_CURRENT_BINARY_DIR}/tt_assets/assets.hpp")
add_custom_command(
  OUTPUT "${_gen}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding assets")
add_custom_target(tt_assets_gen DEPENDS "${_gen}")
add_library(tt_assets INTERFACE)
add_dependencies(tt_assets tt_assets_gen)
target_include_directories(tt_assets INTERFACE "${CMAKE_CURRENT_BINARY_DIR}")
