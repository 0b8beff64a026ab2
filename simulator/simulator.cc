#include "simulator/simulator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <utility>

#include "firmware_host/firmware.h"
#include "firmware_host/pen_tracker.h"
#include "simulator/ink.h"

namespace penrelief::sim {
namespace {

constexpr double kBitsPerByte = 10;  // start, 8 data, stop

}  // namespace

void MachineToAreaMm(const SimConfig& c, double mx, double my, double& ax, double& ay) {
  ax = c.originRight ? c.canvasWidthMm - std::fabs(mx) : std::fabs(mx);
  ay = c.originTop ? std::fabs(my) : c.canvasHeightMm - std::fabs(my);
}

struct Simulator::Impl final : public fw::Hal {
  explicit Impl(const SimConfig& c)
      : config(c), pen(c.firmware.zPen, c.firmware.zPenDownMm), settings(c.firmware) {
    byteSeconds = c.baud > 0 ? kBitsPerByte / c.baud : 0;
    const CanvasGeometry g = CanvasFor(c);
    config.canvasPxPerMm = g.pxPerMm;
    canvasW = g.width, canvasH = g.height;
    canvas.assign(static_cast<size_t>(canvasW) * canvasH, 255);
    penWidth = c.pens.empty() ? c.penWidthMm : c.pens[0].widthMm;
    if (!c.pens.empty()) {
      penMask.assign(canvas.size(), 0);
      pens.push_back({c.pens[0].name, 0, 0, 0, 0});
      penOf.assign(c.pens.size(), -1);
      penOf[0] = 0;
    }
    Boot();
  }

  // fw::Hal
  double NowSeconds() override { return now; }
  void AxesMoved(const double counted[3]) override {
    // Where the pen is: where the firmware counts it, plus what a power cycle lost.
    const double mm[3] = {counted[0] + lost[0], counted[1] + lost[1], counted[2] + lost[2]};
    double from[3] = {pen.Last()[0], pen.Last()[1], pen.Last()[2]};
    bool inked = pen.MoveTo(mm);
    if (observer) observer->Moved(from[0], from[1], mm[0], mm[1], inked);
    double started = lastMoveTime;
    lastMoveTime = now;
    if (!inked) {
      open = false;
      return;
    }
    Ink(from, mm);
    if (!open) {
      trace.emplace_back();
      AddPoint(from[0], from[1], started);
      open = true;
    }
    AddPoint(mm[0], mm[1], now);
  }
  void SetPen(bool down, double) override {
    pen.SetServo(down);
    lastMoveTime = now;
    if (!down) open = false;
  }
  void SerialWrite(const char* data, size_t n) override {
    if (config.faults.silent || !linkUp) return;
    Send(out, lastOut, now + config.faults.replyDelaySeconds,
         reinterpret_cast<const uint8_t*>(data), n);
  }
  bool LoadSettings(fw::Settings* s) override {
    if (!stored) return false;
    *s = storedSettings;
    return true;
  }
  void StoreSettings(const fw::Settings& s) override {
    storedSettings = s;
    stored = true;
  }

  // Power-up, or the reset of a (re)connect; `fromPower` restarts the board
  // from power, so it counts from the origin while the pen stays where it is.
  void Boot(bool fromPower = false) {
    const fw::FirmwareCounters& c = firmware.Counters();  // a reboot clears them
    linesBefore += c.linesReceived;
    okBefore += c.okReplies;
    errorsBefore += c.errorReplies;
    lostBefore += c.bytesLost;
    alarmsBefore += c.alarms;
    if (fromPower) firmware = fw::Firmware();
    firmware.Init(this, settings, config.rxBufferBytes);
    ApplyLineFaults();
    for (int i = 0; i < 3; ++i) lost[i] = pen.Last()[i] - firmware.Position()[i];
    open = false;
  }

  void ApplyLineFaults() {
    fw::LineFaults f;
    f.errorOnLine = config.faults.errorOnLine;
    f.errorCode = static_cast<uint8_t>(config.faults.errorCode);
    f.alarmOnLine = config.faults.alarmOnLine;
    f.alarmCode = static_cast<uint8_t>(config.faults.alarmCode);
    firmware.SetFaults(f);
  }

  void AddPoint(double x, double y, double t) {
    TracePolyline& p = trace.back();
    size_t n = p.x.size();
    if (n >= 2) {
      // Collinear points of one straight move collapse into its end.
      double ax = p.x[n - 1] - p.x[n - 2], ay = p.y[n - 1] - p.y[n - 2];
      double bx = x - p.x[n - 1], by = y - p.y[n - 1];
      double cross = ax * by - ay * bx, dot = ax * bx + ay * by;
      double span = std::hypot(ax + bx, ay + by);
      if (std::fabs(cross) <= 1e-6 * span && dot >= 0) {  // within 1 nm of one line
        p.x[n - 1] = x;
        p.y[n - 1] = y;
        p.t[n - 1] = t;
        return;
      }
    }
    p.x.push_back(x);
    p.y.push_back(y);
    p.t.push_back(t);
  }

  void Ink(const double a[3], const double b[3]) {
    double ax, ay, bx, by;
    MachineToAreaMm(config, a[0], a[1], ax, ay);
    MachineToAreaMm(config, b[0], b[1], bx, by);
    const PixelRect r =
        InkSegment(canvas.data(), canvasW, canvasH, config.canvasPxPerMm, penWidth, ax, ay, bx, by);
    if (!penMask.empty()) MarkPen(r, ax, ay, bx, by);
  }

  // The pixels of the segment the current pen inked get its bit.
  void MarkPen(const PixelRect& rect, double ax, double ay, double bx, double by) {
    const double ppm = config.canvasPxPerMm, r = penWidth / 2;
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    const uint8_t bit = static_cast<uint8_t>(1u << current);
    for (int y = rect.y0; y < rect.y1; ++y)
      for (int x = rect.x0; x < rect.x1; ++x) {
        const double px = (x + 0.5) / ppm, py = (y + 0.5) / ppm;
        double t = len2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0;
        double ex = ax + t * dx - px, ey = ay + t * dy - py;
        if (ex * ex + ey * ey <= r * r) penMask[static_cast<size_t>(y) * canvasW + x] |= bit;
      }
  }

  // The figures since the current pen went in, added to its report in `to`.
  void AddOpenPen(std::vector<PenReport>& to) const {
    if (to.empty()) return;
    PenReport& p = to[static_cast<size_t>(penOf[static_cast<size_t>(current)])];
    p.penDownMm += pen.DownMm() - downAtInsert;
    p.penUpMm += pen.UpMm() - upAtInsert;
    p.penLifts += pen.Lifts() - liftsAtInsert;
    // The plot's time runs from the first motion: so does its first pen's.
    const double from = std::max(insertedAt, firstWorkTime);
    if (firstWork) p.seconds += std::max(lastActivity, from) - from;
  }

  void LinkDown() {
    linkUp = false;
    in.clear();
    out.clear();
  }

  double NextEventIn() const {
    double next = firmware.Working() ? firmware.NextEventIn() : fw::Firmware::kNever;
    if (!in.empty()) next = std::min(next, std::max(0.0, in.front().first - now));
    if (!out.empty()) next = std::min(next, std::max(0.0, out.front().first - now));
    return next;
  }

  // Bytes whose last bit has arrived by now enter the receive buffer.
  void Deliver() {
    while (!in.empty() && in.front().first <= now + 1e-12) {
      uint8_t c = in.front().second;
      in.pop_front();
      firmware.OnRxByte(c);
      rxHighWater = std::max<int64_t>(rxHighWater, firmware.RxBytesUsed());
      ++bytesDelivered;
      if (c == '\n') ++newlinesDelivered;
      const Faults& f = config.faults;
      if (!dropFired && ((f.dropAfterBytes >= 0 && bytesDelivered >= f.dropAfterBytes) ||
                         (f.dropAfterLines >= 0 && newlinesDelivered >= f.dropAfterLines))) {
        dropFired = true;
        LinkDown();
      }
    }
  }

  void PollFirmware() {
    int64_t replies = firmware.Counters().okReplies + firmware.Counters().errorReplies;
    firmware.Poll();
    if (firmware.Counters().okReplies + firmware.Counters().errorReplies != replies && firstWork)
      lastActivity = now;
    if (firmware.Working() && pendingIdle > 0) {
      starvation += pendingIdle;
      pendingIdle = 0;
    }
  }

  // Time until the next reply line ('\n') has fully arrived at the host.
  double NextLineIn() const {
    for (const auto& [at, c] : out)
      if (c == '\n') return std::max(0.0, at - now);
    return fw::Firmware::kNever;
  }

  double Advance(double seconds, bool untilLine) {
    const double start = now, end = now + std::max(0.0, seconds);
    for (;;) {
      Deliver();
      PollFirmware();
      if (now >= end) break;
      double toLine = untilLine ? NextLineIn() : fw::Firmware::kNever;
      if (toLine <= 1e-12) break;
      double dt = end - now;
      dt = std::min(dt, firmware.NextEventIn());
      dt = std::min(dt, toLine);
      if (!in.empty()) dt = std::min(dt, std::max(0.0, in.front().first - now));
      dt = std::min(std::max({dt, 1e-9, fw::Firmware::ClockResolution(now)}), end - now);
      ++clockSteps;
      bool working = firmware.Working();
      if (working && !firstWork) {
        firstWork = true;
        firstWorkTime = now;
      }
      now += dt;
      firmware.Tick();
      if (working) {
        lastActivity = now;
      } else if (firstWork) {
        pendingIdle += dt;
      }
    }
    return now - start;
  }

  // Queues bytes on one direction of the link (`in` or `out`), each arriving a byte time
  // after the one before it, and none before `earliest`.
  void Send(std::deque<std::pair<double, uint8_t>>& link, double& last, double earliest,
            const uint8_t* data, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      last = std::max(earliest, last) + byteSeconds;
      link.emplace_back(last, data[i]);
    }
  }

  SimConfig config;
  fw::PenTracker pen;
  fw::Settings settings, storedSettings;
  bool stored = false;
  fw::Firmware firmware;
  double now = 0, byteSeconds = 0;
  std::deque<std::pair<double, uint8_t>> in, out;
  double lastIn = 0, lastOut = 0;
  bool linkUp = true, dropFired = false;
  int64_t bytesDelivered = 0, newlinesDelivered = 0;
  bool firstWork = false;  // the plot's time runs from the machine's first motion or dwell
  double firstWorkTime = 0, lastActivity = 0, pendingIdle = 0, starvation = 0;
  double lastMoveTime = 0;
  int64_t clockSteps = 0, rxHighWater = 0;
  double lost[3] = {0, 0, 0};  // pen position minus the firmware's count
  int64_t linesBefore = 0, okBefore = 0, errorsBefore = 0, lostBefore = 0, alarmsBefore = 0;
  bool open = false;
  std::vector<TracePolyline> trace;
  int canvasW = 1, canvasH = 1;
  std::vector<uint8_t> canvas;
  SimObserver* observer = nullptr;
  // Pens: the one in the holder, its width, each pen's report (in the order
  // first inserted; penOf maps a pen index to it), and the counters when it went in.
  int current = 0;
  double penWidth = 0.3;
  std::vector<uint8_t> penMask;
  std::vector<PenReport> pens;
  std::vector<int> penOf;
  double downAtInsert = 0, upAtInsert = 0, insertedAt = 0;
  int64_t liftsAtInsert = 0, penChanges = 0;
};

Simulator::Simulator(const SimConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Simulator::~Simulator() = default;

void Simulator::HostWrite(const uint8_t* data, size_t n) {
  Impl& s = *impl_;
  if (!s.linkUp) return;
  s.Send(s.in, s.lastIn, s.now, data, n);
}

void Simulator::InjectToHost(const uint8_t* data, size_t n) {
  Impl& s = *impl_;
  if (!s.linkUp) return;
  s.Send(s.out, s.lastOut, s.now, data, n);
}

double Simulator::NextEventIn() const {
  return impl_->NextEventIn();
}

bool Simulator::AwaitsHost() const {
  const Impl& s = *impl_;
  return s.firmware.Working() && !s.firmware.LineWaiting() && s.in.empty() && s.out.empty();
}

double Simulator::Step() {
  Impl& s = *impl_;
  const double next = s.NextEventIn();
  if (next >= fw::Firmware::kNever) return s.Advance(0, false);
  return s.Advance(std::max(next, fw::Firmware::ClockResolution(s.now)), false);
}

size_t Simulator::HostRead(uint8_t* out, size_t max) {
  Impl& s = *impl_;
  size_t n = 0;
  while (n < max && !s.out.empty() && s.out.front().first <= s.now + 1e-12) {
    out[n++] = s.out.front().second;
    s.out.pop_front();
  }
  return n;
}

void Simulator::Advance(double seconds) {
  impl_->Advance(seconds, false);
}
double Simulator::AdvanceUntilLine(double seconds) {
  return impl_->Advance(seconds, true);
}
double Simulator::Now() const {
  return impl_->now;
}
double Simulator::QuietFor() const {
  const Impl& s = *impl_;
  if (!s.linkUp || !s.in.empty() || !s.out.empty() || !s.firmware.Working()) return 0;
  const double next = s.firmware.NextEventIn();
  return next < fw::Firmware::kNever ? next : 0;
}
size_t Simulator::BytesToHost() const {
  return impl_->out.size();
}
bool Simulator::LinkUp() const {
  return impl_->linkUp;
}

void Simulator::Reconnect() {
  Impl& s = *impl_;
  s.linkUp = true;
  s.in.clear();
  s.out.clear();
  s.lastIn = s.lastOut = s.now;
  s.Boot(s.config.faults.powerCycleOnReconnect);
}

void Simulator::SetFaults(const Faults& faults) {
  impl_->config.faults = faults;
  impl_->ApplyLineFaults();
}

SimReport Simulator::Report() const {
  const Impl& s = *impl_;
  SimReport r;
  r.plotSeconds = s.firstWork ? s.lastActivity - s.firstWorkTime : 0;
  r.penDownMm = s.pen.DownMm();
  r.penUpMm = s.pen.UpMm();
  r.penLifts = s.pen.Lifts();
  const fw::FirmwareCounters& c = s.firmware.Counters();
  r.linesReceived = s.linesBefore + c.linesReceived;
  r.okReplies = s.okBefore + c.okReplies;
  r.errorReplies = s.errorsBefore + c.errorReplies;
  r.bytesLost = s.lostBefore + c.bytesLost;
  r.alarms = s.alarmsBefore + c.alarms;
  r.starvationSeconds = s.starvation;
  r.clockSteps = s.clockSteps;
  r.dwellSeconds = s.firmware.DwellSeconds();
  r.stopDelaySeconds = s.firmware.StopDelaySeconds();
  r.rxHighWater = s.rxHighWater;
  if (!s.config.pens.empty()) {
    r.pens = s.pens;
    s.AddOpenPen(r.pens);
    r.penChanges = s.penChanges;
  }
  return r;
}

const SimConfig& Simulator::Config() const {
  return impl_->config;
}

const std::vector<TracePolyline>& Simulator::Trace() const {
  return impl_->trace;
}
int Simulator::CanvasWidthPx() const {
  return impl_->canvasW;
}
int Simulator::CanvasHeightPx() const {
  return impl_->canvasH;
}
const std::vector<uint8_t>& Simulator::Canvas() const {
  return impl_->canvas;
}
const std::vector<uint8_t>& Simulator::PenMask() const {
  return impl_->penMask;
}

void Simulator::InsertPen(int index) {
  Impl& s = *impl_;
  if (index < 0 || static_cast<size_t>(index) >= s.config.pens.size() || index == s.current) return;
  if (!s.firstWork) {  // before the plot: the pen the holder starts with
    s.penOf.assign(s.config.pens.size(), -1);
    s.penOf[static_cast<size_t>(index)] = 0;
    s.pens.assign(1, {s.config.pens[static_cast<size_t>(index)].name, 0, 0, 0, 0});
    s.current = index;
    s.penWidth = s.config.pens[static_cast<size_t>(index)].widthMm;
    return;
  }
  s.AddOpenPen(s.pens);
  s.current = index;
  s.penWidth = s.config.pens[static_cast<size_t>(index)].widthMm;
  if (s.penOf[static_cast<size_t>(index)] < 0) {
    s.penOf[static_cast<size_t>(index)] = static_cast<int>(s.pens.size());
    s.pens.push_back({s.config.pens[static_cast<size_t>(index)].name, 0, 0, 0, 0});
  }
  s.downAtInsert = s.pen.DownMm();
  s.upAtInsert = s.pen.UpMm();
  s.liftsAtInsert = s.pen.Lifts();
  s.insertedAt = std::max(s.lastActivity, s.now);
  ++s.penChanges;
}

int Simulator::Pen() const {
  return impl_->current;
}

void Simulator::SetObserver(SimObserver* observer) {
  impl_->observer = observer;
}

MachineSample Simulator::Sample() const {
  const Impl& s = *impl_;
  MachineSample m;
  m.t = s.now;
  for (int i = 0; i < 3; ++i) m.mm[i] = s.pen.Last()[i];
  m.penDown = s.firmware.PenDown();
  switch (s.firmware.State()) {
    case fw::MachineState::kIdle:
      m.state = "Idle";
      break;
    case fw::MachineState::kRun:
      m.state = "Run";
      break;
    case fw::MachineState::kHold:
      m.state = "Hold";
      break;
    case fw::MachineState::kAlarm:
      m.state = "Alarm";
      break;
    case fw::MachineState::kHome:
      m.state = "Home";
      break;
    case fw::MachineState::kJog:
      m.state = "Jog";
      break;
    case fw::MachineState::kCheck:
      m.state = "Check";
      break;
    case fw::MachineState::kSleep:
      m.state = "Sleep";
      break;
  }
  m.dwelling = s.firmware.Dwelling();
  m.plannerBlocks = s.settings.plannerBlocks - 1;  // as GRBL, one slot stays empty
  m.plannerUsed = m.plannerBlocks - s.firmware.PlannerBlocksFree();
  m.penLifts = s.pen.Lifts();
  return m;
}

}  // namespace penrelief::sim
