// GPU stage times from timer queries (GL_TIME_ELAPSED): what the GPU spent
// between Begin and End, read once the work is done. One query at a time.
#pragma once

#include <epoxy/gl.h>

namespace penrelief::gl {

class GpuTimer {
 public:
  GpuTimer() { glCreateQueries(GL_TIME_ELAPSED, 1, &query_); }
  ~GpuTimer() { glDeleteQueries(1, &query_); }
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;
  void Begin() { glBeginQuery(GL_TIME_ELAPSED, query_); }
  void End() { glEndQuery(GL_TIME_ELAPSED); }
  // Seconds between Begin and End; waits for the GPU.
  double Seconds() const {
    GLuint64 ns = 0;
    glGetQueryObjectui64v(query_, GL_QUERY_RESULT, &ns);
    return static_cast<double>(ns) * 1e-9;
  }

 private:
  GLuint query_ = 0;
};

}  // namespace penrelief::gl
