#include "viewer/preview_window.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include "GlLayerShader.h"
#include "RenderGlShader.h"
#include "core/atomic_file.h"
#include "core/color.h"
#include "core/error.h"
#include "core/json.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/imgui_layer.h"
#include "gl/program.h"
#include "machine/profile.h"
#include "render/gl/preview_model.h"
#include "render/lines/stroke_io.h"
#include "render/scene/machine_view.h"
#include "render/scene/scene_toml.h"
#include "render/terrain/terrain.h"
#include "toolpath/toolpath.h"
#include "viewer/page_drawing.h"

namespace penrelief::viewer {
namespace {

constexpr double kDegPerPx = 0.2;      // orbit speed
constexpr double kZoomStep = 0.85;     // distance factor per scroll click
constexpr int kPanelPx = 360;          // the panel's width, beside the page (H hides it)
constexpr double kPageZoomStep = 1.5;  // the page's zoom per = or - key

// One input event, from GLFW or from a script line.
struct Event {
  enum Kind { Press, Move, Release, Scroll, Key, Set } kind;
  int button = 0;  // 0 left (orbit), 1 right (pan)
  double x = 0, y = 0;
  std::string name;  // key or slider
};

// "FRAME drag|pan X0 Y0 X1 Y1 STEPS", "FRAME scroll DY", "FRAME key K", "FRAME set NAME VALUE".
std::multimap<int, Event> ReadScript(const std::string& path) {
  std::multimap<int, Event> out;
  std::istringstream in(ReadFile(path));
  std::string line;
  int lineNo = 0;
  auto fail = [&](const std::string& why) {
    ThrowUsage(path + ":" + std::to_string(lineNo) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++lineNo;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    int frame;
    std::string cmd;
    if (!(ls >> frame)) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) fail("expected a frame number");
      continue;
    }
    if (frame < 0 || !(ls >> cmd)) fail("expected FRAME COMMAND ...");
    if (cmd == "drag" || cmd == "pan") {
      double x0, y0, x1, y1;
      int steps;
      if (!(ls >> x0 >> y0 >> x1 >> y1 >> steps) || steps < 1)
        fail(cmd + " needs X0 Y0 X1 Y1 STEPS (STEPS >= 1)");
      int b = cmd == "pan";
      out.insert({frame, {Event::Press, b, x0, y0, {}}});
      for (int k = 1; k <= steps; ++k)
        out.insert({frame + k,
                    {Event::Move, b, x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps, {}}});
      out.insert({frame + steps, {Event::Release, b, x1, y1, {}}});
    } else if (cmd == "scroll") {
      double dy;
      if (!(ls >> dy)) fail("scroll needs DY");
      out.insert({frame, {Event::Scroll, 0, 0, dy, {}}});
    } else if (cmd == "key") {
      std::string k;
      if (!(ls >> k) || k.size() != 1) fail("key needs one letter");
      out.insert({frame, {Event::Key, 0, 0, 0, k}});
    } else if (cmd == "set") {
      std::string name;
      double v;
      if (!(ls >> name >> v)) fail("set needs NAME VALUE");
      static const char* kNames[] = {"light_azimuth", "light_altitude", "max_width",
                                     "slope_weight",  "min_width",      "facets_per_pixel",
                                     "exaggeration",  "pen_width",      "max_tone",
                                     "hachures",      "light_from_view"};
      if (std::find_if(std::begin(kNames), std::end(kNames),
                       [&](const char* n) { return name == n; }) == std::end(kNames))
        fail("unknown slider '" + name + "'");
      out.insert({frame, {Event::Set, 0, v, 0, name}});
    } else {
      fail("unknown command '" + cmd + "' (drag, pan, scroll, key, set)");
    }
  }
  return out;
}

// Distance from the eye to the surface along the view axis (the orbit
// pivot), by marching the ray; a few kilometres when it meets none.
double PivotDistance(const render_gl::PreviewModel& model) {
  const terrain::Camera& cam = model.camera();
  const terrain::BSplineSurface& s = model.surface();
  double step = 25.0;
  for (double t = cam.nearM(); t < 200000.0; t += step, step *= 1.02) {
    glm::dvec3 p = cam.eye() + cam.forward() * t;
    std::optional<glm::dvec2> uv = terrain::ParamsAtXY(s, {p.x, p.y});
    if (uv && s.Position(uv->x, uv->y).z >= p.z) return t;
  }
  return 5000.0;
}

terrain::ViewParams Orbit(const terrain::Camera& cam, double pivot, double dx, double dy) {
  terrain::ViewParams v = cam.params();
  const glm::dvec3 center = cam.eye() + cam.forward() * pivot;
  v.azimuthDeg = std::fmod(v.azimuthDeg + dx * kDegPerPx + 360.0, 360.0);
  v.altitudeDeg = std::clamp(v.altitudeDeg - dy * kDegPerPx, -89.0, 89.0);
  glm::dvec3 f = mesh::LightVector(v.azimuthDeg, v.altitudeDeg);  // the same az/alt convention
  glm::dvec3 eye = center - f * pivot;
  v.eastingM = eye.x + cam.originXY().x;
  v.northingM = eye.y + cam.originXY().y;
  v.elevationM = eye.z;
  return v;
}

terrain::ViewParams Pan(const terrain::Camera& cam, double pivot, double dx, double dy) {
  terrain::ViewParams v = cam.params();
  const double mPerPx = pivot / cam.focalPx();
  glm::dvec3 eye = cam.eye() - cam.right() * (dx * mPerPx) + cam.up() * (dy * mPerPx);
  v.eastingM = eye.x + cam.originXY().x;
  v.northingM = eye.y + cam.originXY().y;
  v.elevationM = eye.z;
  return v;
}

terrain::ViewParams Zoom(const terrain::Camera& cam, double pivot, double clicks) {
  terrain::ViewParams v = cam.params();
  glm::dvec3 eye = cam.eye() + cam.forward() * (pivot * (1.0 - std::pow(kZoomStep, clicks)));
  v.eastingM = eye.x + cam.originXY().x;
  v.northingM = eye.y + cam.originXY().y;
  v.elevationM = eye.z;
  return v;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Whether the GL renderer is a software rasterizer, where the CPU draws coarse frames faster.
bool SoftwareRenderer(const std::string& renderer) {
  for (const char* name : {"llvmpipe", "softpipe", "swrast"})
    if (renderer.find(name) != std::string::npos) return true;
  return false;
}

class PreviewApp {
 public:
  explicit PreviewApp(const PreviewOptions& o) : o_(o) {
    if (o.script) script_ = ReadScript(*o.script);
    if (o.machine) machine_ = machine::LoadMachine(*o.machine);
    scene::Scene scene = scene::LoadScene(o.scenePath);
    // With the machine's pens each layer is drawn for its own pen (render --machine's rules).
    const bool pens = machine_ && !scene.layerPens.empty();
    if (pens) scene::DrawForPens(scene, *machine_);
    lines::PreviewSize page =
        lines::PreviewSizeFor(terrain::Camera(scene.view, terrain::LocalOriginFor(scene.view)));
    int w = o.width, h = o.height;
    if (w <= 0 || h <= 0) {  // the page at one pixel per pixel, within 1600 x 1000, and the panel
      double k = std::min({1.0, 1600.0 / page.width, 1000.0 / page.height});
      w = std::max(1, static_cast<int>(std::lround(page.width * k))) + (o.noUi ? 0 : kPanelPx);
      h = std::max(1, static_cast<int>(std::lround(page.height * k)));
    }
    ctx_ = gl::CreateWindowContext({w, h, "penrelief preview: " + o.scenePath, true});
    GLFWwindow* win = ctx_->Window();
    glfwSetWindowUserPointer(win, this);
    glfwSetMouseButtonCallback(win, [](GLFWwindow* wnd, int button, int action, int) {
      auto* app = static_cast<PreviewApp*>(glfwGetWindowUserPointer(wnd));
      double x, y;
      glfwGetCursorPos(wnd, &x, &y);
      if (button > 1) return;
      app->live_.push_back(
          {action == GLFW_PRESS ? Event::Press : Event::Release, button, x, y, {}});
    });
    glfwSetCursorPosCallback(win, [](GLFWwindow* wnd, double x, double y) {
      auto* app = static_cast<PreviewApp*>(glfwGetWindowUserPointer(wnd));
      app->live_.push_back({Event::Move, 0, x, y, {}});
    });
    glfwSetScrollCallback(win, [](GLFWwindow* wnd, double, double dy) {
      auto* app = static_cast<PreviewApp*>(glfwGetWindowUserPointer(wnd));
      app->live_.push_back({Event::Scroll, 0, 0, dy, {}});
    });
    glfwSetKeyCallback(win, [](GLFWwindow* wnd, int key, int, int action, int) {
      auto* app = static_cast<PreviewApp*>(glfwGetWindowUserPointer(wnd));
      if (action != GLFW_PRESS) return;
      const char* name = glfwGetKeyName(key, 0);
      if (name && name[1] == '\0')
        app->live_.push_back(
            {Event::Key, 0, 0, 0, std::string(1, static_cast<char>(std::toupper(name[0])))});
    });
    ui_ = std::make_unique<gl::ImGuiLayer>(win);
    pageProgram_ = gl::Program("page", {{GL_VERTEX_SHADER, gl::GlLayerShader("blit.vert")},
                                        {GL_FRAGMENT_SHADER, gl::RenderGlShader("page.frag")}});
    glCreateVertexArrays(1, &vao_);
    Timer t;
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win, &fw, &fh);
    const glm::ivec2 area = PageArea(fw, fh);
    model_ = std::make_unique<render_gl::PreviewModel>(scene, area.x, area.y);
    if (machine_) model_->SetPenWidthPt(machine_->penWidthMm / terrain::kMmPerPt);
    if (pens) model_->SetPens(scene::PenLayers(scene, *machine_, model_->VisibleStrokes()));
    model_->SetCoarseOnCpu(o.coarse == "cpu" ||
                           (o.coarse == "auto" && SoftwareRenderer(ctx_->Renderer())));
    initialSeconds_ = t.Lap();
    pivot_ = PivotDistance(*model_);
    edit_ = model_->scene();
    lastGood_ = edit_;
    UpdatePlotEstimate();
  }
  ~PreviewApp() {
    glDeleteVertexArrays(1, &vao_);
    model_.reset();
    ui_.reset();
  }

  int Run() {
    std::optional<std::vector<uint8_t>> shot;
    int fw = 0, fh = 0;
    for (int frame = 0; o_.frames < 0 ? !glfwWindowShouldClose(ctx_->Window()) : frame < o_.frames;
         ++frame) {
      Frame(frame, fw, fh);
      if (o_.screenshot && frame + 1 == o_.frames) shot = gl::ReadPixelsRgba(0, 0, fw, fh, fh);
      ctx_->Present();
    }
    WriteOutputs(fw, fh, std::move(shot));
    return 0;
  }

 private:
  // The frame's events: the window's (all but keys left out while ImGui
  // wants the mouse) and the script's for frame `frame`.
  std::vector<Event> FrameEvents(int frame) {
    glfwPollEvents();
    const bool wantsMouse = !o_.noUi && ui_->WantsMouse();
    std::vector<Event> events;
    for (const Event& e : live_)
      if (!(wantsMouse && e.kind != Event::Key)) events.push_back(e);
    live_.clear();
    for (auto [it, end] = script_.equal_range(frame); it != end; ++it) events.push_back(it->second);
    return events;
  }

  // One frame: the input and the panel, the page and the window, each timed
  // under the frame's kind of work; fw x fh is the window's framebuffer.
  void Frame(int frame, int& fw, int& fh) {
    Timer timer;
    std::string kind = Handle(FrameEvents(frame));
    ui_->NewFrame();
    if (!o_.noUi) Panel();
    kind = ApplyEdits(kind);
    if (kind == "idle" && dragging_ < 0 && model_->FitDue()) {
      model_
          ->FitHachures();  // a frame without edits: the lines fitted to the tone, as render draws
      kind = "fit";
    }
    const double inputMs = 1e3 * timer.Seconds();
    Timer drawTimer;
    glfwGetFramebufferSize(ctx_->Window(), &fw, &fh);
    std::optional<double> direct;
    const double pageGpuMs = DrawPageArea(kind, fw, fh, direct);
    glFinish();
    if (kind != "idle") RecordPageStages(kind, drawTimer, pageGpuMs, inputMs);
    Timer windowTimer;
    if (!direct) DrawWindow(fw, fh);
    glFinish();
    const double windowMs = 1e3 * windowTimer.Lap();
    ui_->Render();
    glFinish();
    if (kind != "idle") {
      stages_[kind]["window"].push_back(windowMs);
      stages_[kind]["ui"].push_back(1e3 * windowTimer.Lap());
    }
    double ms = 1e3 * timer.Lap();
    times_[kind].push_back(ms);
    lastFrameMs_ = ms;
  }

  // The page at the size of its area in the fw x fh window; returns its GPU
  // ms. A restyle by candidate lists goes straight into the window's page
  // area (no page texture and blit: about 10 ms a frame on llvmpipe), its
  // GPU seconds then in `direct`.
  double DrawPageArea(const std::string& kind, int fw, int fh, std::optional<double>& direct) {
    const glm::ivec2 area = PageArea(fw, fh);
    model_->SetOutputSize(area.x, area.y);
    if (kind == "restyle") {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, area.x, area.y);
      direct = model_->DrawRestyleOnto(area.x, area.y);
      glViewport(0, 0, fw, fh);
      restylesIntoWindow_ += direct.has_value();
    }
    return 1e3 * (direct ? *direct : model_->DrawPage());
  }

  // The model's build stages for this frame, its page draw (`drawTimer`'s
  // lap) and the input's ms, under the frame's kind of work.
  void RecordPageStages(const std::string& kind, Timer& drawTimer, double pageGpuMs,
                        double inputMs) {
    const render_gl::PreviewBuildTimes& b = model_->buildTimes();
    std::map<std::string, std::vector<double>>& st = stages_[kind];
    if (model_->hachures()) st["hachures"].push_back(1e3 * b.hachures);
    if (!model_->hachures() && !model_->coarse()) st["lists"].push_back(1e3 * b.lists);
    if (kind != "restyle") {
      st["mesh"].push_back(1e3 * b.mesh);
      st["segments"].push_back(1e3 * b.segments);
      st["upload"].push_back(1e3 * b.upload);
      st["plan"].push_back(1e3 * b.plan);
      st["mask"].push_back(1e3 * b.mask);
    }
    st["draw"].push_back(1e3 * drawTimer.Lap());
    st["draw_gpu"].push_back(pageGpuMs);
    st["input"].push_back(inputMs);
  }

  // --screenshot (the last frame: `shot`, or the window read now) and
  // --stats; encoded first, then written, so a failure leaves none.
  void WriteOutputs(int fw, int fh, std::optional<std::vector<uint8_t>> shot) {
    std::string png, stats;
    if (o_.screenshot) {
      if (!shot) shot = gl::ReadPixelsRgba(0, 0, fw, fh, fh);
      Image img(fw, fh, 3);
      for (size_t k = 0; k < static_cast<size_t>(fw) * fh; ++k)
        for (int c = 0; c < 3; ++c) img.pixels[k * 3 + c] = (*shot)[k * 4 + c];
      png = EncodePng(img);
    }
    if (o_.stats) stats = Stats(fw, fh);
    if (o_.screenshot) WriteFileAtomic(*o_.screenshot, png);
    if (o_.stats) WriteFileAtomic(*o_.stats, stats);
  }

  // Mouse and keys: returns the frame's kind of work.
  std::string Handle(const std::vector<Event>& events) {
    std::string kind = "idle";
    for (const Event& e : events) {
      switch (e.kind) {
        case Event::Press:
          dragging_ = e.button;
          lastX_ = e.x;
          lastY_ = e.y;
          pivot_ = PivotDistance(*model_);
          break;
        case Event::Move:
          if (dragging_ < 0) break;
          if (e.x != lastX_ || e.y != lastY_) {
            const terrain::Camera& cam = model_->camera();
            pendingView_ = dragging_ == 0 ? Orbit(cam, pivot_, e.x - lastX_, e.y - lastY_)
                                          : Pan(cam, pivot_, e.x - lastX_, e.y - lastY_);
            model_->MoveCoarse(*pendingView_);
            kind = "orbit";
          }
          lastX_ = e.x;
          lastY_ = e.y;
          break;
        case Event::Release:
          dragging_ = -1;
          if (model_->coarse()) refreshDue_ = true;
          break;
        case Event::Scroll:
          model_->MoveCoarse(Zoom(model_->camera(), pivot_, e.y));
          refreshDue_ = true;
          kind = "orbit";
          break;
        case Event::Key:
          if (e.name == "S") SaveScene();
          if (e.name == "E") Export();
          if (e.name == "H") o_.noUi = !o_.noUi;
          if (e.name == "=" || e.name == "-" || e.name == "0") ZoomPage(e.name);
          break;
        case Event::Set:
          SetSlider(e.name, e.x);
          break;
      }
    }
    if (kind == "idle" && refreshDue_ && dragging_ < 0) {
      refreshDue_ = false;
      scene::Scene s = model_->scene();
      Refresh(s);
      kind = "refresh";
    }
    return kind;
  }

  void SetSlider(const std::string& name, double v) {
    if (name == "light_azimuth") {
      edit_.style.lightAzimuthDeg = v;
      edit_.style.light = lines::LightMode::Fixed;
    }
    if (name == "light_altitude") edit_.style.lightAltitudeDeg = v;
    if (name == "max_width") edit_.style.maxWidthPt = v;
    if (name == "slope_weight") edit_.style.slopeWeight = v;
    if (name == "min_width") edit_.style.minWidthPt = v;
    if (name == "facets_per_pixel") edit_.tessellation.facetsPerPixel = v;
    if (name == "exaggeration") edit_.view.verticalExaggeration = v;
    if (name == "pen_width") edit_.hachures.penWidthMm = v;
    if (name == "max_tone") edit_.hachures.maxTone = v;
    if (name == "hachures")
      edit_.hachures.method = v != 0 ? lines::DrawMethod::Hachures : lines::DrawMethod::Drainage;
    if (name == "light_from_view")
      edit_.style.light = v != 0 ? lines::LightMode::View : lines::LightMode::Fixed;
  }

  // The panel, beside the page (never over it), the full height of the window.
  void Panel() {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(ctx_->Window(), &fw, &fh);
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(fw - kPanelPx), 0), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(kPanelPx, static_cast<float>(fh)), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(1.0f);
    ImGui::Begin("penrelief", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    auto slider = [](const char* label, double* v, double lo, double hi) {
      float f = static_cast<float>(*v);
      if (ImGui::SliderFloat(label, &f, static_cast<float>(lo), static_cast<float>(hi))) *v = f;
    };
    int method = edit_.hachures.method == lines::DrawMethod::Hachures ? 1 : 0;
    if (ImGui::Combo("method", &method, "drainage\0hachures\0")) SetSlider("hachures", method);
    bool fromView = edit_.style.light == lines::LightMode::View;
    if (ImGui::Checkbox("light from the view", &fromView)) SetSlider("light_from_view", fromView);
    double azimuth = lines::LitFor(edit_.style, model_->camera()).lightAzimuthDeg;
    const double shown = azimuth;
    slider("light azimuth", &azimuth, 0, 360);
    if (azimuth != shown) SetSlider("light_azimuth", azimuth);
    slider("light altitude", &edit_.style.lightAltitudeDeg, 0, 90);
    if (method == 1) {
      slider("pen (mm)", &edit_.hachures.penWidthMm, 0.05, 2);
      slider("max tone", &edit_.hachures.maxTone, edit_.hachures.minTone + 0.01, 1);
    } else {
      slider("MW (pt)", &edit_.style.maxWidthPt, 0.1, 6);
      slider("min width (pt)", &edit_.style.minWidthPt, 0, 3);
    }
    slider("SW", &edit_.style.slopeWeight, 0, 1);
    slider("facets / px", &edit_.tessellation.facetsPerPixel, 0.05, 2);
    slider("exaggeration", &edit_.view.verticalExaggeration, 0.5, 4);
    LayerToggles();
    ImGui::TextWrapped("%s", Status().c_str());
    if (!error_.empty()) ImGui::TextColored(ImVec4(0.7f, 0, 0, 1), "%s", error_.c_str());
    ImGui::TextDisabled("drag: orbit, right drag: pan, wheel: move in");
    ImGui::TextDisabled("= and -: zoom the page, 0: all of it");
    ImGui::TextDisabled("S: save, E: export, H: hide this panel");
    const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    panelRect_ = {pos.x, pos.y, size.x, size.y};
    ImGui::End();
  }

  // A checkbox per layer the drawing has, in its pen's colour with pens.
  void LayerToggles() {
    const unsigned present = model_->PresentClasses();
    unsigned shown = model_->shownClasses();
    for (int c = 0; c < lines::kStrokeClassCount; ++c) {
      if (!(present & (1u << c))) continue;
      const lines::StrokeClass cls = static_cast<lines::StrokeClass>(c);
      if (const lines::SvgPen* pen = PenOf(cls)) {
        const std::optional<Rgb> rgb = ParseCssColor(pen->color);
        const ImVec4 col(rgb ? rgb->r / 255.0f : 0, rgb ? rgb->g / 255.0f : 0,
                         rgb ? rgb->b / 255.0f : 0, 1);
        ImGui::ColorButton(lines::StrokeClassName(cls), col, ImGuiColorEditFlags_NoTooltip,
                           ImVec2(12, 12));
        ImGui::SameLine();
      }
      bool on = (shown & (1u << c)) != 0;
      if (ImGui::Checkbox(lines::StrokeClassName(cls), &on)) {
        shown = on ? shown | (1u << c) : shown & ~(1u << c);
        model_->ShowClasses(shown);
      }
      ImGui::SameLine();
    }
    ImGui::NewLine();
  }

  const lines::SvgPen* PenOf(lines::StrokeClass cls) const {
    for (const lines::SvgPen& p : model_->pens())
      if (p.classes & (1u << static_cast<unsigned>(cls))) return &p;
    return nullptr;
  }

  std::string Status() const {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%zu facets, %zu strokes, %.1f ms/frame%s", model_->facets(),
                  model_->segments(), lastFrameMs_, model_->coarse() ? " (coarse)" : "");
    std::string s = buf;
    if (model_->hachures()) s += ", hachures: restyles recomputed on the CPU";
    if (plotSeconds_) {
      std::snprintf(buf, sizeof buf, ", plot %.0f min on %s", *plotSeconds_ / 60.0,
                    machine_->name.c_str());
      s += buf;
    }
    return s;
  }

  // Slider edits: a restyle is uniforms only (or the hachures traced again);
  // the method, the pen, the ceiling, density and exaggeration rebuild.
  std::string ApplyEdits(std::string kind) {
    const scene::Scene& cur = model_->scene();
    const lines::StyleParams &a = edit_.style, &b = cur.style;
    if (a.light != b.light || a.lightAzimuthDeg != b.lightAzimuthDeg ||
        a.lightAltitudeDeg != b.lightAltitudeDeg || a.maxWidthPt != b.maxWidthPt ||
        a.slopeWeight != b.slopeWeight || a.minWidthPt != b.minWidthPt) {
      model_->Restyle(a);
      if (kind == "idle") kind = "restyle";
    }
    const lines::HachureParams &h = edit_.hachures, &g = cur.hachures;
    if (edit_.tessellation.facetsPerPixel != cur.tessellation.facetsPerPixel ||
        edit_.view.verticalExaggeration != cur.view.verticalExaggeration || h.method != g.method ||
        h.penWidthMm != g.penWidthMm || h.maxTone != g.maxTone) {
      scene::Scene s = cur;
      s.tessellation.facetsPerPixel = edit_.tessellation.facetsPerPixel;
      s.view.verticalExaggeration = edit_.view.verticalExaggeration;
      s.hachures.method = h.method;
      s.hachures.penWidthMm = h.penWidthMm;
      s.hachures.maxTone = h.maxTone;
      Refresh(s);
      kind = "refresh";
    }
    edit_ = model_->scene();
    return kind;
  }

  void Refresh(const scene::Scene& s) {
    try {
      model_->Refresh(s);
      error_.clear();
      UpdatePlotEstimate();
    } catch (const Error& e) {
      error_ = e.what();  // say why and go back to the last view that built
      model_->Refresh(lastGood_);
    }
    lastGood_ = model_->scene();
    edit_ = model_->scene();
  }

  void UpdatePlotEstimate() {
    if (!machine_) return;
    toolpath::ToolpathParams p;
    p.orderPasses = 4;  // an estimate while the view changes
    plotSeconds_ =
        toolpath::BuildPenPlan(DrawingFromStrokes(model_->VisibleStrokes()), *machine_, p, false)
            .stats.final.plotSeconds;
  }

  // The page area: the window less the panel beside it (all of it when hidden).
  glm::ivec2 PageArea(int fw, int fh) const {
    return {o_.noUi ? fw : std::max(1, fw - kPanelPx), std::max(1, fh)};
  }

  void DrawWindow(int fw, int fh) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fw, fh);
    glClearColor(0.55f, 0.55f, 0.55f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    // The page texture is the page area's size, the page fitted in it: one texel a pixel.
    const gl::Framebuffer& page = model_->page();
    glViewport(0, fh - page.height(), page.width(), page.height());
    pageProgram_.Use();
    glUniform1i(pageProgram_.Uniform("colour"), model_->colourPage() ? 1 : 0);
    glTextureParameteri(page.colorTexture(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(page.colorTexture(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTextureUnit(0, page.colorTexture());
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glViewport(0, 0, fw, fh);
  }

  // = and -: the page zoomed about the point under the cursor, 0: the whole page.
  void ZoomPage(const std::string& key) {
    const render_gl::InkView& v = model_->view();
    double x = 0.5 * v.width, y = 0.5 * v.height;
    glfwGetCursorPos(ctx_->Window(), &x, &y);
    if (!(x >= 0 && y >= 0 && x < v.width && y < v.height)) x = 0.5 * v.width, y = 0.5 * v.height;
    const glm::dvec2 at = (glm::dvec2(x, y) - v.offsetPx) / v.pxPerMm;
    const double z = key == "0"   ? 1.0
                     : key == "=" ? model_->pageZoom() * kPageZoomStep
                                  : model_->pageZoom() / kPageZoomStep;
    // Keep the page point under the cursor where it is.
    const glm::dvec2 centre = at - (glm::dvec2(x, y) - 0.5 * glm::dvec2(v.width, v.height)) /
                                       (v.pxPerMm * z / model_->pageZoom());
    model_->SetPageZoom(z, centre);
  }

  void SaveScene() {
    WriteFileAtomic(o_.outStem + ".toml", scene::SceneToToml(model_->scene(), o_.scenePath));
    std::printf("penrelief preview: saved the view as %s.toml\n", o_.outStem.c_str());
  }

  // E: the saved view's drawing as the preview made it, its strokes clipped
  // against the GPU's mask (what `render --backend gl` of the saved scene writes).
  void Export() {
    if (model_->coarse()) Refresh(model_->scene());
    if (model_->FitDue()) model_->FitHachures();  // what render draws: the lines fitted to the tone
    SaveScene();
    const std::string scenePath = o_.outStem + ".toml";
    const lines::StrokeSet visible = model_->VisibleStrokes();
    lines::SvgParams svg;
    svg.widthStepPt = model_->scene().svgWidthStepPt;
    svg.title = "penrelief: " + scenePath;
    const std::string svgText = lines::EncodeSvg(visible, svg);
    std::string gcode;
    if (machine_)
      gcode = toolpath::BuildPenPlan(DrawingFromStrokes(visible), *machine_,
                                     toolpath::ToolpathParams{}, false)
                  .gcode;
    WriteFileAtomic(o_.outStem + ".svg", svgText);
    if (machine_) WriteFileAtomic(o_.outStem + ".gcode", gcode);
    std::string what = o_.outStem + ".svg";
    if (machine_) what += " and " + o_.outStem + ".gcode";
    std::printf("penrelief preview: exported %s\n", what.c_str());
  }

  std::string Stats(int fw, int fh) const {
    JsonWriter w;
    w.BeginObject();
    w.Key("scene").String(o_.scenePath);
    w.Key("gl_renderer").String(ctx_->Renderer());
    w.Key("window_px").BeginArray().Int(fw).Int(fh).EndArray();
    w.Key("page_px")
        .BeginArray()
        .Int(model_->page().width())
        .Int(model_->page().height())
        .EndArray();
    // Window pixels, x y width height from the top left: the page as drawn, and the panel.
    const render_gl::InkView& v = model_->view();
    const glm::dvec2 page(model_->camera().pageWidthMm(), model_->camera().pageHeightMm());
    w.Key("page_rect_px")
        .BeginArray()
        .Number(v.offsetPx.x, 1)
        .Number(v.offsetPx.y, 1)
        .Number(page.x * v.pxPerMm, 1)
        .Number(page.y * v.pxPerMm, 1)
        .EndArray();
    if (!o_.noUi) {
      w.Key("panel_rect_px").BeginArray();
      for (float x : panelRect_) w.Number(x, 1);
      w.EndArray();
    }
    w.Key("page_zoom").Number(model_->pageZoom(), 3);
    w.Key("facets").Int(static_cast<int64_t>(model_->facets()));
    w.Key("strokes").Int(static_cast<int64_t>(model_->segments()));
    w.Key("coarse").Bool(model_->coarse());
    w.Key("coarse_frames").String(model_->coarseOnCpu() ? "cpu" : "gl");
    w.Key("method").String(model_->hachures() ? "hachures" : "drainage");
    if (model_->hachures()) w.Key("restyle").String("hachures recomputed on the CPU");
    w.Key("initial_build_s").Number(initialSeconds_, 4);
    w.Key("restyles_into_window").Int(restylesIntoWindow_);
    w.Key("frames").BeginObject();
    for (const auto& [kind, ms] : times_) {
      w.Key(kind).BeginObject();
      w.Key("count").Int(static_cast<int64_t>(ms.size()));
      w.Key("median_ms").Number(Median(ms), 2);
      w.Key("max_ms").Number(*std::max_element(ms.begin(), ms.end()), 2);
      if (auto st = stages_.find(kind); st != stages_.end()) {
        w.Key("stage_median_ms").BeginObject();
        for (const auto& [stage, sms] : st->second) w.Key(stage).Number(Median(sms), 2);
        w.EndObject();
      }
      w.EndObject();
    }
    w.EndObject();
    if (plotSeconds_) w.Key("plot_estimate_s").Number(*plotSeconds_, 1);
    if (!error_.empty()) w.Key("error").String(error_);
    w.EndObject();
    return w.str();
  }

  PreviewOptions o_;
  std::multimap<int, Event> script_;
  std::vector<Event> live_;
  std::optional<machine::MachineProfile> machine_;
  std::unique_ptr<gl::Context> ctx_;
  std::unique_ptr<gl::ImGuiLayer> ui_;
  gl::Program pageProgram_;
  GLuint vao_ = 0;
  std::unique_ptr<render_gl::PreviewModel> model_;
  scene::Scene edit_;
  scene::Scene lastGood_;  // the last scene that built at full quality
  std::optional<terrain::ViewParams> pendingView_;
  int dragging_ = -1;
  double lastX_ = 0, lastY_ = 0, pivot_ = 5000.0;
  bool refreshDue_ = false;
  int64_t restylesIntoWindow_ = 0;  // restyle frames drawn straight into the window
  double initialSeconds_ = 0, lastFrameMs_ = 0;
  std::optional<double> plotSeconds_;
  std::array<float, 4> panelRect_{};  // the panel as ImGui last placed it
  std::string error_;
  std::map<std::string, std::vector<double>> times_;
  // Per kind of frame, its stages (PreviewBuildTimes and the page's draw), ms.
  std::map<std::string, std::map<std::string, std::vector<double>>> stages_;
};

}  // namespace

int RunPreviewWindow(const PreviewOptions& options) {
  PreviewApp app(options);
  return app.Run();
}

}  // namespace penrelief::viewer
