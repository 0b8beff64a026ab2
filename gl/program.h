// Shader programs from sources embedded in the binary at build time (see
// embed.cmake: files under gl/shaders/ and render/gl/shaders/, no run-time reads).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <epoxy/gl.h>

namespace penrelief::gl {

struct ShaderStage {
  GLenum type;  // GL_VERTEX_SHADER, GL_TESS_CONTROL_SHADER, ...
  std::string_view source;
};

// Compiles and links the stages into a program. Throws a data Error naming
// the program, the failing stage and the first line of its log.
GLuint BuildProgram(const std::string& name, const std::vector<ShaderStage>& stages);

// An owned program (deleted with the object).
class Program {
 public:
  Program() = default;
  Program(const std::string& name, const std::vector<ShaderStage>& stages)
      : id_(BuildProgram(name, stages)) {}
  Program(Program&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Program& operator=(Program&& o) noexcept {
    std::swap(id_, o.id_);
    return *this;
  }
  ~Program() {
    if (id_) glDeleteProgram(id_);
  }
  GLuint id() const { return id_; }
  void Use() const { glUseProgram(id_); }
  GLint Uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

}  // namespace penrelief::gl
