#include "core/render/shader_program.hpp"

#include <stdexcept>
#include <vector>

#include <glad/gl.h>

namespace tt::render {

namespace {
unsigned compile(GLenum type, const char* src, const std::string& name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len) + 1);
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw std::runtime_error("shader " + name + " does not compile: " + log.data());
  }
  return s;
}
}  // namespace

unsigned compile_program(const char* vs, const char* fs, const std::string& name) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs, name + " (vertex)");
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs, name + " (fragment)");
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len) + 1);
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw std::runtime_error("program " + name + " does not link: " + log.data());
  }
  return p;
}

}  // namespace tt::render
