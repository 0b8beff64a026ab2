// The virtual pen plotter: the firmware core (firmware_host/) on virtual
// hardware and a virtual clock, behind a byte link that behaves like the
// device's serial port. Host code talks to it only through bytes, so the same
// streaming code drives it and a real plotter.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware_host/settings.h"

namespace penrelief::sim {

// Faults a test can inject (all off by default).
struct Faults {
  int64_t dropAfterLines = -1;  // the link goes down after this many lines received
  int64_t dropAfterBytes = -1;  // ... or this many bytes
  int64_t errorOnLine = -1;     // answer error:errorCode to this line (1-based) and skip it
  int errorCode = 20;
  int64_t alarmOnLine = -1;  // raise ALARM:alarmCode when this line arrives
  int alarmCode = 1;
  double replyDelaySeconds = 0.0;  // every reply leaves this much later
  bool silent = false;             // never answer anything (not even the banner)
  // Reconnect restarts the board from power, as a board that reboots on DTR
  // and has no homing: it counts from the origin wherever the pen is.
  bool powerCycleOnReconnect = false;
};

// A pen the virtual machine may hold: its tip and its ink.
struct SimPen {
  std::string name = "pen";
  double widthMm = 0.3;
  uint8_t rgb[3] = {0, 0, 0};
};

// What the virtual machine is: filled from a MachineProfile by the caller.
struct SimConfig {
  fw::Settings firmware;  // what the firmware boots with ($ settings, pen kind, planner)
  double penWidthMm = 0.3;
  // Named pens (at most 8; empty: one black pen of penWidthMm): the paper
  // keeps which pens inked each pixel, the report each pen's figures; the
  // holder starts with pens[0].
  std::vector<SimPen> pens;
  int baud = 115200;  // 10 bits a byte on the wire; 0: infinitely fast
  int rxBufferBytes = 128;
  double canvasPxPerMm = 10.0;
  double canvasWidthMm = 210, canvasHeightMm = 297;  // the machine's drawable area
  // Where the machine origin sits on the area, so the canvas shows the page
  // upright: area x = originRight ? W - |x| : |x|, area y = originTop ? |y| : H - |y|.
  bool originTop = false, originRight = false;
  Faults faults;
};

// One pen-down polyline as drawn, with the virtual time of each point.
struct TracePolyline {
  std::vector<double> x, y, t;  // machine mm, seconds
};

// One pen's share of a plot: what it drew while it was in the holder.
struct PenReport {
  std::string name;
  double penDownMm = 0, penUpMm = 0;
  int64_t penLifts = 0;
  double seconds = 0;  // virtual time from its insertion to the next pen's (or the plot's end)
};

struct SimReport {
  double plotSeconds = 0;  // virtual time from the machine's first motion (or dwell) to its last
  double penDownMm = 0, penUpMm = 0;
  int64_t penLifts = 0;
  int64_t linesReceived = 0, okReplies = 0, errorReplies = 0;
  int64_t bytesLost = 0;         // arrived while the receive buffer was full
  double starvationSeconds = 0;  // of the plot time, idle (nothing to do: the link starved it)
  int64_t alarms = 0;
  int64_t clockSteps = 0;       // virtual-clock steps taken (each jumps to the next event)
  double dwellSeconds = 0;      // of the plot time, in G4 dwells
  double stopDelaySeconds = 0;  // of the plot time, in GRBL's $1 stop delays
  int64_t rxHighWater = 0;      // the most bytes the receive buffer held at once
  std::vector<PenReport> pens;  // with named pens: each pen's, in the order first inserted
  int64_t penChanges = 0;       // pens inserted after the first
};

// Area millimetres (top-left origin, y down) of a machine position, as the canvas shows it.
void MachineToAreaMm(const SimConfig& config, double mx, double my, double& ax, double& ay);

// What a viewer sees of the machine as it runs (the simulator window).
struct MachineSample {
  double t = 0;              // virtual seconds
  double mm[3] = {0, 0, 0};  // machine position
  bool penDown = false, dwelling = false;
  const char* state = "Idle";  // GRBL's: Idle, Run, Hold, Alarm, Home
  int plannerUsed = 0, plannerBlocks = 0;
  int64_t penLifts = 0;
};

// Receives the machine's moves as the virtual machine makes them; called on
// the thread that runs Advance, so it must be quick and must not call back.
class SimObserver {
 public:
  virtual ~SimObserver() = default;
  // The axes moved in a straight line from (x0, y0) to (x1, y1), machine mm,
  // inking the paper or not.
  virtual void Moved(double x0, double y0, double x1, double y1, bool inked) = 0;
};

class Simulator {
 public:
  explicit Simulator(const SimConfig& config);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Host to device: the bytes enter the virtual wire now and arrive at the
  // baud rate as virtual time advances. Ignored while the link is down.
  void HostWrite(const uint8_t* data, size_t n);
  // Device to host: copies out the bytes that have arrived by now.
  size_t HostRead(uint8_t* out, size_t max);
  // Runs the firmware and the machine for `seconds` of virtual time, jumping
  // from event to event (a byte in, a reply line out, a block end, a dwell's end).
  void Advance(double seconds);
  // As Advance, but stops as soon as a whole reply line has arrived at the
  // host; returns the virtual seconds advanced.
  double AdvanceUntilLine(double seconds);
  double Now() const;
  // Virtual seconds to the next thing the device or its wire does (a byte
  // arriving either way, a block end, the end of a dwell or a stop delay);
  // a huge number (fw::Firmware::kNever) when nothing is pending.
  double NextEventIn() const;
  // Advances to that next event (at least the clock's resolution), running
  // what is due; returns the virtual seconds advanced (0 when nothing is pending).
  double Step();
  // True while the machine works, no whole line waits in its receive buffer
  // and the wire is quiet both ways: what it does next may need the host's
  // next bytes (the served plotter holds its clock for a client that owes them).
  bool AwaitsHost() const;
  // Device to host: bytes put on the wire now, behind what is already on it
  // (line noise in the fault campaign).
  void InjectToHost(const uint8_t* data, size_t n);
  // Virtual seconds from now to the firmware's next event while it works and
  // no byte is on the wire either way: nothing reaches the host before then
  // unless the host sends. 0 when idle, held, or bytes are in flight.
  double QuietFor() const;
  // Bytes on the wire to the host that have not arrived yet.
  size_t BytesToHost() const;
  // True while the (virtual) cable is plugged in; fault injection pulls it.
  bool LinkUp() const;
  // Plugs the cable back in; the device resets as a USB-serial board does on
  // connect (DTR), so motion stops, the banner is sent, and the paper and
  // trace are kept.
  void Reconnect();
  // Faults from now on (a test that breaks the link or silences the device mid-plot).
  void SetFaults(const Faults& faults);

  SimReport Report() const;
  const SimConfig& Config() const;
  const std::vector<TracePolyline>& Trace() const;
  // The ink canvas as 8-bit grey (0 = ink), canvasWidthPx x canvasHeightPx,
  // row 0 at the area's top edge.
  int CanvasWidthPx() const;
  int CanvasHeightPx() const;
  const std::vector<uint8_t>& Canvas() const;
  // With named pens: per pixel, bit k set where pens[k] inked it; else empty.
  const std::vector<uint8_t>& PenMask() const;

  // A person puts pens[index] into the holder (at a pen change, the machine
  // paused): from now on it inks, at its width and in its colour. Before the
  // first byte arrives it is the pen the plot starts with (no change).
  void InsertPen(int index);
  int Pen() const;

  // Moves go to `observer` (nullptr: none) from now on.
  void SetObserver(SimObserver* observer);
  // The machine now: position, pen, GRBL state, planner fill.
  MachineSample Sample() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penrelief::sim
