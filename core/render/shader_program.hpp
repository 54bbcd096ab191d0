#pragma once
// Compiling and linking GLSL programs; throws std::runtime_error with the driver's log.
#include <string>

namespace tt::render {

unsigned compile_program(const char* vertex_src, const char* fragment_src, const std::string& name);

}  // namespace tt::render
