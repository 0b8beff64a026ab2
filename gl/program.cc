#include "gl/program.h"

#include "core/error.h"

namespace penrelief::gl {
namespace {

const char* StageName(GLenum type) {
  switch (type) {
    case GL_VERTEX_SHADER:
      return "vertex";
    case GL_TESS_CONTROL_SHADER:
      return "tessellation control";
    case GL_TESS_EVALUATION_SHADER:
      return "tessellation evaluation";
    case GL_GEOMETRY_SHADER:
      return "geometry";
    case GL_FRAGMENT_SHADER:
      return "fragment";
    case GL_COMPUTE_SHADER:
      return "compute";
    default:
      return "unknown";
  }
}

std::string FirstLine(std::string log) {
  size_t end = log.find('\n');
  if (end != std::string::npos) log.resize(end);
  while (!log.empty() && (log.back() == '\r' || log.back() == ' ')) log.pop_back();
  return log.empty() ? "no log" : log;
}

std::string ShaderLog(GLuint s) {
  GLint len = 0;
  glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
  std::string log(static_cast<size_t>(std::max(len, 1)), '\0');
  glGetShaderInfoLog(s, len, nullptr, log.data());
  return FirstLine(log.c_str());
}

std::string ProgramLog(GLuint p) {
  GLint len = 0;
  glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
  std::string log(static_cast<size_t>(std::max(len, 1)), '\0');
  glGetProgramInfoLog(p, len, nullptr, log.data());
  return FirstLine(log.c_str());
}

}  // namespace

GLuint BuildProgram(const std::string& name, const std::vector<ShaderStage>& stages) {
  GLuint program = glCreateProgram();
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  for (const ShaderStage& st : stages) {
    GLuint s = glCreateShader(st.type);
    shaders.push_back(s);
    const char* src = st.source.data();
    GLint len = static_cast<GLint>(st.source.size());
    glShaderSource(s, 1, &src, &len);
    glCompileShader(s);
    GLint ok = GL_FALSE;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      std::string log = ShaderLog(s);
      cleanup();
      glDeleteProgram(program);
      ThrowData("shader " + name + " (" + StageName(st.type) + ") does not compile: " + log +
                "; use --backend cpu");
    }
    glAttachShader(program, s);
  }
  glLinkProgram(program);
  cleanup();
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::string log = ProgramLog(program);
    glDeleteProgram(program);
    ThrowData("shader " + name + " does not link: " + log + "; use --backend cpu");
  }
  return program;
}

}  // namespace penrelief::gl
