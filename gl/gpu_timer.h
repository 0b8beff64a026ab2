// GPU stage times from timer queries: two GL_TIMESTAMP counters around the
// work, read once it is done. (llvmpipe reports GL_TIME_ELAPSED queries that
// span several draws wrongly; timestamps are exact there too.)
#pragma once

#include <epoxy/gl.h>

namespace penrelief::gl {

class GpuTimer {
 public:
  GpuTimer() { glCreateQueries(GL_TIMESTAMP, 2, queries_); }
  ~GpuTimer() { glDeleteQueries(2, queries_); }
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;
  void Begin() { glQueryCounter(queries_[0], GL_TIMESTAMP); }
  void End() { glQueryCounter(queries_[1], GL_TIMESTAMP); }
  // Seconds between Begin and End as the GPU saw them; waits for the GPU.
  double Seconds() const {
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(queries_[0], GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(queries_[1], GL_QUERY_RESULT, &t1);
    return t1 > t0 ? static_cast<double>(t1 - t0) * 1e-9 : 0.0;
  }

 private:
  GLuint queries_[2] = {0, 0};
};

}  // namespace penrelief::gl
