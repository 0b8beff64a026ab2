// The preview window: the drawing in a window as it will be on the page, with
// orbit, pan and zoom (coarse while the mouse moves, full quality on release),
// sliders for the light, the widths, the density and the exaggeration, S to
// save the view as a scene, E to export it. Scriptable for tests: --frames N
// renders N frames without waiting for input, --script replays timed events.
#pragma once

#include <optional>
#include <string>

namespace penrelief::viewer {

struct PreviewOptions {
  std::string scenePath;
  int frames = -1;  // -1: until the window closes
  std::optional<std::string> screenshot, stats, script, machine;
  std::string outStem = "preview";
  int width = 0, height = 0;
  bool noUi = false;
  std::string coarse = "auto";  // coarse frames: cpu, gl, or auto (cpu on a software rasterizer)
};

// Opens the scene's preview window and runs it until it closes (or for
// options.frames frames); returns the exit code.
int RunPreviewWindow(const PreviewOptions& options);

}  // namespace penrelief::viewer
