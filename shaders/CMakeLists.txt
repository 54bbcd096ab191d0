# GLSL sources embedded into the binary at build time: each shaders/*.glsl becomes a
# string constant tt::shaders::<name> in a generated header.
file(GLOB _glsl CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.glsl")
set(_gen "${CMAKE_CURRENT_BINARY_DIR}/tt_shaders/shaders.hpp")
add_custom_command(
  OUTPUT "${_gen}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${_glsl} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding GLSL shaders")
add_custom_target(tt_shaders_gen DEPENDS "${_gen}")
add_library(tt_shaders INTERFACE)
add_dependencies(tt_shaders tt_shaders_gen)
target_include_directories(tt_shaders INTERFACE "${CMAKE_CURRENT_BINARY_DIR}")
