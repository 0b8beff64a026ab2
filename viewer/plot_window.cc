#include "viewer/plot_window.h"

#include <GLFW/glfw3.h>
#include <epoxy/gl.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>

#include "SimWindowShader.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/imgui_layer.h"
#include "gl/program.h"
#include "simulator/machine_config.h"
#include "viewer/layout.h"

namespace penrelief::viewer {
namespace {

constexpr double kFrameS = 1.0 / 60;   // frames are paced to 60 a second at most
constexpr double kInkBudgetS = 0.008;  // inking per frame while the plot runs
constexpr double kPenMarkerPx = 6;

std::string FactorName(double f) {
  if (f <= 0) return "max";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%gx", f);
  return buf;
}

// A growable vertex buffer of 2D float points.
class PointBuffer {
 public:
  PointBuffer() {
    glCreateBuffers(1, &vbo_);
    glCreateVertexArrays(1, &vao_);
    glEnableVertexArrayAttrib(vao_, 0);
    glVertexArrayAttribFormat(vao_, 0, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao_, 0, 0);
  }
  ~PointBuffer() {
    glDeleteBuffers(1, &vbo_);
    glDeleteVertexArrays(1, &vao_);
  }
  // Makes floats [from, data.size()) of the buffer equal to `data`'s.
  void Sync(const std::vector<float>& data, size_t from) {
    if (data.size() > capacity_) {
      capacity_ = std::max<size_t>(1024, data.size() * 2);
      glNamedBufferData(vbo_, static_cast<GLsizeiptr>(capacity_ * sizeof(float)), nullptr,
                        GL_DYNAMIC_DRAW);
      glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, 2 * sizeof(float));
      from = 0;
    }
    if (data.size() > from)
      glNamedBufferSubData(vbo_, static_cast<GLintptr>(from * sizeof(float)),
                           static_cast<GLsizeiptr>((data.size() - from) * sizeof(float)),
                           data.data() + from);
    floats_ = data.size();
  }
  void Draw(GLenum mode) const {
    if (floats_ < 2) return;
    glBindVertexArray(vao_);
    glDrawArrays(mode, 0, static_cast<GLsizei>(floats_ / 2));
  }

 private:
  GLuint vbo_ = 0, vao_ = 0;
  size_t capacity_ = 0, floats_ = 0;
};

}  // namespace

WindowKey KeyAction(int key) {
  switch (key) {
    case GLFW_KEY_1:
    case GLFW_KEY_KP_1:
      return WindowKey::Speed1;
    case GLFW_KEY_2:
    case GLFW_KEY_KP_2:
      return WindowKey::Speed10;
    case GLFW_KEY_3:
    case GLFW_KEY_KP_3:
      return WindowKey::Speed100;
    case GLFW_KEY_4:
    case GLFW_KEY_KP_4:
      return WindowKey::SpeedMax;
    case GLFW_KEY_SPACE:
      return WindowKey::Hold;
    case GLFW_KEY_T:
      return WindowKey::Travel;
    case GLFW_KEY_ESCAPE:
      return WindowKey::Abort;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER:
      return WindowKey::Confirm;
    default:
      return WindowKey::None;
  }
}

void RequireDisplay() {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    ThrowData(
        "--window: no display to open the simulator window on (DISPLAY is not set); run under "
        "xvfb-run -a, or leave out --window");
}

struct PlotWindow::Impl {
  Impl(const machine::MachineProfile& m, const PlotWindowOptions& o)
      : machine(m), options(o), area(sim::ConfigFromMachine(m)) {
    gl::WindowOptions wo;
    wo.width = o.width, wo.height = o.height, wo.title = o.title, wo.visible = o.visible;
    context = gl::CreateWindowContext(wo);
    GLFWwindow* w = context->Window();
    glfwSetWindowUserPointer(w, this);
    glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
      if (action != GLFW_PRESS) return;
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(win));
      WindowKey k = KeyAction(key);
      if (k != WindowKey::None) self->keys.push_back(k);
    });
    ui = std::make_unique<gl::ImGuiLayer>(w);
    paper = gl::Program("simulator window paper",
                        {{GL_VERTEX_SHADER, gl::SimWindowShader("paper.vert")},
                         {GL_FRAGMENT_SHADER, gl::SimWindowShader("paper.frag")}});
    lines = gl::Program("simulator window lines",
                        {{GL_VERTEX_SHADER, gl::SimWindowShader("lines.vert")},
                         {GL_FRAGMENT_SHADER, gl::SimWindowShader("lines.frag")}});
    glCreateVertexArrays(1, &emptyVao);
    travelBuf = std::make_unique<PointBuffer>();
    overlayBuf = std::make_unique<PointBuffer>();
    controls.timeFactor = o.timeFactor;
    Reset();
  }

  ~Impl() {
    if (inkTex) glDeleteTextures(1, &inkTex);
    glDeleteVertexArrays(1, &emptyVao);
  }

  // Fresh paper and a fresh feed for the next Run.
  void Reset() {
    feed = std::make_unique<PlotFeed>();
    model = std::make_unique<ViewModel>(area);
    feeder.reset();
    follower.reset();
    watched = nullptr;
    travelSynced = 0;
    paperStale = true;
    controls.abort = false;
    controls.holdWanted = false;
    aborted = closeAsked = false;
    if (inkTex) glDeleteTextures(1, &inkTex);
    InkPyramid& ink = model->Ink();
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    baseLevel = 0;
    while (baseLevel + 1 < ink.Levels() &&
           std::max(ink.Width(baseLevel), ink.Height(baseLevel)) > maxSize)
      ++baseLevel;
    glCreateTextures(GL_TEXTURE_2D, 1, &inkTex);
    glTextureStorage2D(inkTex, ink.Levels() - baseLevel, GL_R8, ink.Width(baseLevel),
                       ink.Height(baseLevel));
    glTextureParameteri(inkTex, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(inkTex, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(inkTex, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(inkTex, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    for (int level = baseLevel; level < ink.Levels(); ++level)
      Upload(level, sim::PixelRect{0, 0, ink.Width(level), ink.Height(level)});
  }

  void Upload(int level, const sim::PixelRect& r) {
    if (level < baseLevel) return;
    const InkPyramid& ink = model->Ink();
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, ink.Width(level));
    glTextureSubImage2D(inkTex, level - baseLevel, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0, GL_RED,
                        GL_UNSIGNED_BYTE,
                        ink.Pixels(level) + static_cast<size_t>(r.y0) * ink.Width(level) + r.x0);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  }

  void HandleKeys() {
    for (WindowKey k : keys) {
      switch (k) {
        case WindowKey::Speed1:
          controls.timeFactor = 1;
          break;
        case WindowKey::Speed10:
          controls.timeFactor = 10;
          break;
        case WindowKey::Speed100:
          controls.timeFactor = 100;
          break;
        case WindowKey::SpeedMax:
          controls.timeFactor = 0;
          break;
        case WindowKey::Hold:
          controls.holdWanted = !controls.holdWanted.load();
          break;
        case WindowKey::Travel:
          showTravel = !showTravel;
          break;
        case WindowKey::Abort:
          Abort();
          break;
        case WindowKey::Confirm:
          confirmed = true;
          break;
        case WindowKey::None:
          break;
      }
    }
    keys.clear();
    if (glfwWindowShouldClose(context->Window())) {
      Abort();  // closing the window is Esc
      closeAsked = true;
    }
  }

  void Abort() {
    controls.abort = true;
    aborted = true;
  }

  // The plot's pending question (empty: none), answered by Enter or Esc this frame.
  std::string AnswerPlotQuestion() {
    std::lock_guard<std::mutex> lock(askMutex);
    if (plotQuestion.empty() || plotAnswer >= 0) {
      questionShown = false;
      return {};
    }
    if (!questionShown) {  // an Enter pressed before the question does not answer it
      questionShown = true;
      confirmed = false;
      return plotQuestion;
    }
    if (confirmed || aborted) {
      plotAnswer = confirmed ? 1 : 0;
      confirmed = false;
      askDone.notify_all();
      return {};
    }
    return plotQuestion;
  }

  // Takes what the plot sent and inks within the frame's budget; true when all is drawn.
  bool Pull(bool& ended) {
    FeedBatch b = feed->Take();
    ended = b.status.ended;
    model->Add(std::move(b));
    if (follower) {
      std::vector<ViewMove> moves;
      follower->Update(model->MutableStatus(), moves);
      model->AddMoves(moves);
    }
    return model->Apply(ended ? -1 : kInkBudgetS);
  }

  void DrawOverlayLines(const std::vector<float>& pts, GLenum mode, const float tint[4]) {
    overlayBuf->Sync(pts, 0);
    glUniform4fv(lines.Uniform("tint"), 1, tint);
    overlayBuf->Draw(mode);
  }

  // Redraws the paper where the canvas changed (all of it when stale): each
  // pixel the area mean of the canvas under it (paper.frag).
  void DrawPaper(const AreaLayout& lay, int fw, int fh,
                 const std::vector<sim::PixelRect>& changed) {
    if (!paperStale && changed.empty()) return;
    paperFbo->Bind();
    if (paperStale) {
      glClearColor(1, 1, 1, 1);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    const float ndc[4] = {static_cast<float>(lay.left / fw * 2 - 1),
                          static_cast<float>(1 - (lay.top + lay.height) / fh * 2),
                          static_cast<float>((lay.left + lay.width) / fw * 2 - 1),
                          static_cast<float>(1 - lay.top / fh * 2)};
    paper.Use();
    glUniform4fv(paper.Uniform("rect"), 1, ndc);
    const InkPyramid& pyramid = model->Ink();
    glUniform1f(paper.Uniform("texelsPerPixel"),
                static_cast<float>(pyramid.Width(baseLevel) / lay.width));
    glUniform1i(paper.Uniform("maxLevel"), pyramid.Levels() - 1 - baseLevel);
    glBindTextureUnit(0, inkTex);
    glBindVertexArray(emptyVao);
    std::vector<sim::PixelRect> rects = changed;
    if (paperStale || rects.size() > 64) {
      sim::PixelRect all;
      for (const sim::PixelRect& r : rects) all.Add(r);
      if (paperStale) all = sim::PixelRect{0, 0, pyramid.Width(0), pyramid.Height(0)};
      rects = {all};
    }
    const double scale = lay.width / pyramid.Width(0);  // screen pixels per canvas pixel
    glEnable(GL_SCISSOR_TEST);
    for (const sim::PixelRect& r : rects) {
      const int x0 = std::max(0, static_cast<int>(std::floor(lay.left + r.x0 * scale)) - 1);
      const int y0 = std::max(0, static_cast<int>(std::floor(lay.top + r.y0 * scale)) - 1);
      const int x1 = std::min(fw, static_cast<int>(std::ceil(lay.left + r.x1 * scale)) + 1);
      const int y1 = std::min(fh, static_cast<int>(std::ceil(lay.top + r.y1 * scale)) + 1);
      if (x1 <= x0 || y1 <= y0) continue;
      glScissor(x0, fh - y1, x1 - x0, y1 - y0);
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    glDisable(GL_SCISSOR_TEST);
    paperStale = false;
  }

  void DrawFrame(const std::string& question) {
    GLFWwindow* w = context->Window();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(w, &fw, &fh);
    fw = std::max(fw, 1), fh = std::max(fh, 1);
    if (!fbo || fbo->width() != fw || fbo->height() != fh) {
      gl::FramebufferOptions fo;
      fo.depth = false;
      fbo = std::make_unique<gl::Framebuffer>(fw, fh, fo);
      paperFbo = std::make_unique<gl::Framebuffer>(fw, fh, fo);
      paperStale = true;
    }
    std::vector<sim::PixelRect> changed;
    model->Ink().Settle([&](int level, const sim::PixelRect& r) {
      Upload(level, r);
      if (level == 0) changed.push_back(r);
    });
    const AreaLayout lay = FitArea(fw, fh, area.canvasWidthMm, area.canvasHeightMm);
    DrawPaper(lay, fw, fh, changed);
    fbo->Bind();
    glDisable(GL_DEPTH_TEST);
    glClearColor(0.42f, 0.44f, 0.47f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    // The paper, kept drawn in its own buffer: a frame redraws only where ink changed.
    const int px0 = static_cast<int>(std::floor(lay.left)),
              py0 = static_cast<int>(std::floor(lay.top));
    const int px1 = static_cast<int>(std::ceil(lay.left + lay.width));
    const int py1 = static_cast<int>(std::ceil(lay.top + lay.height));
    glBlitNamedFramebuffer(paperFbo->id(), fbo->id(), px0, fh - py1, px1, fh - py0, px0, fh - py1,
                           px1, fh - py0, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    fbo->Bind();

    // Everything else is drawn in area millimetres.
    lines.Use();
    const float mmToNdc[4] = {
        static_cast<float>(2 * lay.pxPerMm / fw), static_cast<float>(-2 * lay.pxPerMm / fh),
        static_cast<float>(lay.left / fw * 2 - 1), static_cast<float>(1 - lay.top / fh * 2)};
    glUniform4fv(lines.Uniform("mmToNdc"), 1, mmToNdc);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    const float W = static_cast<float>(area.canvasWidthMm),
                H = static_cast<float>(area.canvasHeightMm);
    const float border[4] = {0.2f, 0.2f, 0.2f, 1.0f};
    DrawOverlayLines({0, 0, W, 0, W, H, 0, H}, GL_LINE_LOOP, border);
    if (showTravel) {
      const std::vector<float>& t = model->Travel();
      travelBuf->Sync(t, travelSynced >= 4 ? travelSynced - 4 : 0);
      travelSynced = t.size();
      const float tint[4] = {0.25f, 0.55f, 0.95f, 0.35f};
      glUniform4fv(lines.Uniform("tint"), 1, tint);
      travelBuf->Draw(GL_LINES);
    }
    DrawAxes(lay);
    DrawPen(lay);
    glDisable(GL_BLEND);

    ui->NewFrame();
    StatusLine(fw, fh, lay, question);
    ui->Render();

    glBlitNamedFramebuffer(fbo->id(), 0, 0, 0, fw, fh, 0, 0, fw, fh, GL_COLOR_BUFFER_BIT,
                           GL_NEAREST);
    context->Present();
  }

  // The origin corner and the directions the machine's axes count, as the profile states them.
  void DrawAxes(const AreaLayout& lay) {
    const float W = static_cast<float>(area.canvasWidthMm),
                H = static_cast<float>(area.canvasHeightMm);
    const float len = 0.12f * std::min(W, H), head = 0.25f * len;
    const float dx = area.originRight ? -1.0f : 1.0f;
    const float dy = area.originTop ? 1.0f : -1.0f;
    // Drawn just outside the paper, from its origin corner, so they never cover ink.
    const float off = static_cast<float>(8 / lay.pxPerMm);
    const float ox = (area.originRight ? W : 0) - dx * off,
                oy = (area.originTop ? 0 : H) - dy * off;
    const float red[4] = {0.85f, 0.15f, 0.1f, 1}, green[4] = {0.1f, 0.6f, 0.2f, 1};
    DrawOverlayLines(
        {ox, oy, ox + dx * len, oy, ox + dx * len, oy, ox + dx * (len - head), oy + 0.4f * head,
         ox + dx * len, oy, ox + dx * (len - head), oy - 0.4f * head},
        GL_LINES, red);
    DrawOverlayLines(
        {ox, oy, ox, oy + dy * len, ox, oy + dy * len, ox + 0.4f * head, oy + dy * (len - head), ox,
         oy + dy * len, ox - 0.4f * head, oy + dy * (len - head)},
        GL_LINES, green);
    // Labels beyond each arrow's tip (text is placed by its top-left corner).
    const double xTip = lay.left + (ox + dx * len) * lay.pxPerMm,
                 xTipY = lay.top + oy * lay.pxPerMm;
    const double yTipX = lay.left + ox * lay.pxPerMm,
                 yTip = lay.top + (oy + dy * len) * lay.pxPerMm;
    axisLabel[0] = {static_cast<float>(dx > 0 ? xTip + 4 : xTip - 18),
                    static_cast<float>(xTipY - 7)};
    axisLabel[1] = {static_cast<float>(yTipX - 4),
                    static_cast<float>(dy < 0 ? yTip - 18 : yTip + 4)};
  }

  void DrawPen(const AreaLayout& lay) {
    const FeedStatus& s = model->Status();
    if (!s.hasMachine) return;
    const float r = static_cast<float>(kPenMarkerPx / lay.pxPerMm);
    const float cx = static_cast<float>(s.penX), cy = static_cast<float>(s.penY);
    auto circle = [&](float radius, bool fan) {
      std::vector<float> pts;
      pts.reserve(54);
      if (fan) pts.push_back(cx), pts.push_back(cy);
      for (int i = 0; i <= 24; ++i) {
        const float a = static_cast<float>(i) * 6.2831853f / 24;
        pts.push_back(cx + radius * std::cos(a));
        pts.push_back(cy + radius * std::sin(a));
      }
      return pts;
    };
    const float down[4] = {0.9f, 0.1f, 0.1f, 0.85f}, up[4] = {0.1f, 0.25f, 0.8f, 0.9f},
                dwell[4] = {0.95f, 0.6f, 0.0f, 0.9f};
    if (s.penDown)
      DrawOverlayLines(circle(r * 0.6f, true), GL_TRIANGLE_FAN, down);
    else
      DrawOverlayLines(circle(r, false), GL_LINE_STRIP, up);
    if (s.dwelling) DrawOverlayLines(circle(r * 1.6f, false), GL_LINE_STRIP, dwell);
  }

  void StatusLine(int fw, int fh, const AreaLayout&, const std::string& question) {
    const FeedStatus& s = model->Status();
    ImDrawList* fg = ImGui::GetForegroundDrawList();
    // A negative axis counts into the area with negative coordinates.
    fg->AddText(axisLabel[0], IM_COL32(200, 30, 20, 255), machine.xSign < 0 ? "-X" : "X");
    fg->AddText(axisLabel[1], IM_COL32(20, 140, 40, 255), machine.ySign < 0 ? "-Y" : "Y");
    ImGui::SetNextWindowPos(ImVec2(0, static_cast<float>(fh - kStatusLinePx)));
    ImGui::SetNextWindowSize(ImVec2(static_cast<float>(fw), static_cast<float>(kStatusLinePx)));
    ImGui::Begin("status", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                     ImGuiWindowFlags_NoNav);
    char planner[32] = "-";
    if (s.plannerUsed >= 0)
      std::snprintf(planner, sizeof planner, "%d/%d", s.plannerUsed, s.plannerBlocks);
    ImGui::Text("lines %lld / %lld   time %s   ETA %s   lifts %lld   %s   planner %s   pen %s",
                static_cast<long long>(s.linesAcked), static_cast<long long>(s.linesTotal),
                FormatClock(s.elapsedS).c_str(), FormatClock(s.etaS).c_str(),
                static_cast<long long>(s.penLifts), s.state.empty() ? "-" : s.state.c_str(),
                planner,
                s.dwelling  ? "dwell"
                : s.penDown ? "down"
                            : "up");
    std::string speed =
        follower ? std::string("device (real time)") : FactorName(controls.timeFactor.load());
    if (!question.empty())
      ImGui::Text("%s   [Enter] yes   [Esc] no", question.c_str());
    else if (s.ended)
      ImGui::Text("%s   [Esc] or close the window to quit",
                  s.finished ? "plot finished" : ("stopped: " + s.stopMessage).c_str());
    else
      ImGui::Text(
          "speed %s [1] 1x [2] 10x [3] 100x [4] max   [space] %s   [t] travel %s   [Esc] abort",
          speed.c_str(), controls.holdWanted ? "resume" : "hold", showTravel ? "on" : "off");
    ImGui::End();
  }

  void Screenshot() {
    if (!options.screenshot || !fbo) return;
    Image image(fbo->width(), fbo->height(), 4);
    image.pixels = fbo->ReadPixelsRgba(0, 0, fbo->width(), fbo->height());
    WriteFileAtomic(*options.screenshot, EncodePng(image));
  }

  void Pace(double frameStart) {
    const double work = SteadySeconds() - frameStart;
    stats.workMs.push_back(1000 * work);
    if (work < kFrameS) std::this_thread::sleep_for(std::chrono::duration<double>(kFrameS - work));
  }

  machine::MachineProfile machine;
  PlotWindowOptions options;
  sim::SimConfig area;
  std::unique_ptr<gl::Context> context;
  std::unique_ptr<gl::ImGuiLayer> ui;
  gl::Program paper, lines;
  GLuint emptyVao = 0, inkTex = 0;
  int baseLevel = 0;
  std::unique_ptr<gl::Framebuffer> fbo, paperFbo;
  bool paperStale = true;
  std::unique_ptr<PointBuffer> travelBuf, overlayBuf;
  size_t travelSynced = 0;
  ImVec2 axisLabel[2];

  PlotControls controls;
  std::unique_ptr<PlotFeed> feed;
  std::unique_ptr<ViewModel> model;
  std::unique_ptr<SimFeeder> feeder;
  std::unique_ptr<DeviceFollower> follower;
  sim::Simulator* watched = nullptr;

  std::vector<WindowKey> keys;
  bool showTravel = true, aborted = false, closeAsked = false, confirmed = false;
  // A question from the plot's thread (a pen change), shown until Enter or Esc.
  std::mutex askMutex;
  std::condition_variable askDone;
  std::string plotQuestion;
  int plotAnswer = -1;  // 1 go on, 0 abort, -1 not yet
  bool questionShown = false;
  FrameStats stats;
};

PlotWindow::PlotWindow(const machine::MachineProfile& machine, const PlotWindowOptions& options) {
  RequireDisplay();
  impl_ = std::make_unique<Impl>(machine, options);
}

PlotWindow::~PlotWindow() = default;

std::unique_ptr<drivers::Transport> PlotWindow::WatchSimulator(sim::Simulator& sim,
                                                               drivers::Transport& link) {
  Impl& s = *impl_;
  s.Reset();
  s.feeder = std::make_unique<SimFeeder>(s.area, *s.feed);
  s.watched = &sim;
  sim.SetObserver(s.feeder.get());
  SimFeeder* feeder = s.feeder.get();
  return PaceTransport(link, s.controls.timeFactor, [feeder, &sim] { feeder->Publish(sim); });
}

void PlotWindow::FollowDevice(const drivers::GcodeJob& job) {
  Impl& s = *impl_;
  s.Reset();
  s.follower = std::make_unique<DeviceFollower>(job, s.machine);
}

void PlotWindow::Hook(drivers::PlotOptions& options) {
  WatchPlot(options, *impl_->feed, impl_->controls);
}

drivers::PlotResult PlotWindow::Run(const std::function<drivers::PlotResult()>& plot,
                                    bool returnWhenDone) {
  Impl& s = *impl_;
  drivers::PlotResult result;
  std::exception_ptr error;
  std::thread worker([&] {
    try {
      result = plot();
    } catch (...) {
      error = std::current_exception();
    }
    if (s.feeder && s.watched) {
      s.feeder->Publish(*s.watched, true);
      s.watched->SetObserver(nullptr);
    }
    s.feed->Update([&](FeedStatus& st) {
      st.ended = true;
      st.finished = !error && result.stream.stop == drivers::StopKind::Finished;
      st.aborted = !error && result.stream.stop == drivers::StopKind::Aborted;
      st.stopMessage = error ? std::string("error") : result.stream.message;
    });
  });
  try {
    for (;;) {
      const double start = SteadySeconds();
      glfwPollEvents();
      s.HandleKeys();
      bool ended = false;
      const bool drawn = s.Pull(ended);
      s.DrawFrame(s.AnswerPlotQuestion());
      // An abort from elsewhere (Ctrl-C on the terminal) closes the window as Esc does.
      const bool abortedElsewhere = ended && s.model->Status().aborted;
      if (ended && drawn &&
          (returnWhenDone || s.options.exitWhenDone || s.aborted || abortedElsewhere || error))
        break;
      s.Pace(start);
    }
  } catch (...) {
    s.Abort();
    worker.join();
    throw;
  }
  worker.join();
  s.Screenshot();
  if (error) std::rethrow_exception(error);
  return result;
}

bool PlotWindow::Ask(const std::string& question, const std::function<int()>& answer) {
  Impl& s = *impl_;
  s.confirmed = false;
  s.aborted = false;
  for (;;) {
    const double start = SteadySeconds();
    glfwPollEvents();
    s.HandleKeys();
    s.DrawFrame(question);
    const int a = answer ? answer() : -1;
    if (s.confirmed || a == 1) return true;
    if (s.aborted || a == 0) return false;
    s.Pace(start);
  }
}

bool PlotWindow::AskFromPlot(const std::string& question) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.askMutex);
  s.plotQuestion = question;
  s.plotAnswer = -1;
  s.askDone.wait(lock, [&] { return s.plotAnswer >= 0; });
  s.plotQuestion.clear();
  return s.plotAnswer == 1;
}

bool PlotWindow::Aborted() const {
  return impl_->aborted;
}

const FrameStats& PlotWindow::Stats() const {
  return impl_->stats;
}

}  // namespace penrelief::viewer
