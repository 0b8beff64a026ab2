// Fuzz target: the firmware's G-code line parser, line by line with the modal
// state carried, then the whole input through the firmware (system commands,
// settings, planner, executor) on a virtual clock. The machine's own time is
// bounded by a step budget: a move of 1e11 mm takes as long on the virtual
// machine as on a real one.
#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware_host/firmware.h"
#include "firmware_host/gcode.h"

namespace {

// A HAL on a virtual clock that drops what the firmware says.
class FuzzHal final : public penrelief::fw::Hal {
 public:
  double now = 0;
  double NowSeconds() override { return now; }
  void AxesMoved(const double*) override {}
  void SetPen(bool, double) override {}
  void SerialWrite(const char*, size_t) override {}
  bool LoadSettings(penrelief::fw::Settings*) override { return false; }
  void StoreSettings(const penrelief::fw::Settings&) override {}
};

constexpr int kStepBudget = 20000;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace penrelief::fw;
  if (size > 4096) return -1;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ModalState state;
  const CoordData coords;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    // Cleaned as the firmware cleans a line: upper case, no spaces.
    std::string line;
    for (size_t i = start; i < end; ++i) {
      char c = text[i];
      if (c == ' ' || c == '\r' || c == '\t') continue;
      if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
      line += c;
    }
    if (!line.empty() && line.size() < 256) {
      GcodeBlock block;
      if (ParseGcodeLine(line.data(), static_cast<int>(line.size()), state, coords, &block) ==
          Status::kOk)
        state = block.next;
    }
    start = end + 1;
  }
  FuzzHal hal;
  Firmware fw;
  fw.Init(&hal, Settings());
  int steps = 0;
  auto step = [&] {
    const double dt = fw.NextEventIn();
    if (dt >= Firmware::kNever || ++steps > kStepBudget) return false;
    hal.now += dt;
    fw.Tick();
    fw.Poll();
    return true;
  };
  start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    while (!fw.Ready())
      if (!step()) return 0;
    fw.FeedLine(text.data() + start, end - start);
    fw.FeedLine("\n", 1);
    start = end + 1;
  }
  while ((!fw.Ready() || fw.Working()) && step()) {
  }
  return 0;
}
