// The in-process simulator as a Transport on its virtual clock: Read advances
// the simulator from event to event until a reply line arrives or the deadline
// passes, so a long dwell or a slow move costs a few steps, not one per tick.
#include <algorithm>
#include <chrono>
#include <thread>

#include "drivers/transport.h"
#include "simulator/simulator.h"

namespace penrelief::drivers {
namespace {

class SimTransport : public Transport {
 public:
  SimTransport(sim::Simulator& device, double step, double factor)
      : device_(device), step_(step), factor_(factor) {}

  void Write(const uint8_t* data, size_t n) override {
    CheckUp();
    device_.HostWrite(data, n);
  }

  size_t Read(uint8_t* out, size_t max, double deadline) override {
    for (;;) {
      CheckUp();
      size_t n = device_.HostRead(out, max);
      if (n > 0) return n;
      double now = device_.Now();
      if (now >= deadline - 1e-9) return 0;  // rounding: never Advance by nothing
      // Paced to wall time, a step is at most step_ of wall time so Ctrl-C stays prompt.
      double dt = deadline - now;
      if (factor_ > 0) dt = std::min(dt, step_ * factor_);
      dt = device_.AdvanceUntilLine(dt);
      if (factor_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(dt / factor_));
    }
  }

  void Flush() override {}
  void Close() override { closed_ = true; }
  double Now() const override { return device_.Now(); }
  double QuietFor() const override { return factor_ > 0 ? 0.0 : device_.QuietFor(); }
  std::string Description() const override { return "in-process simulator on virtual time"; }

 private:
  void CheckUp() const {
    if (closed_) throw LinkLost("simulator: link closed");
    if (!device_.LinkUp()) throw LinkLost("simulator: link lost (cable pulled)");
  }
  sim::Simulator& device_;
  double step_, factor_;
  bool closed_ = false;
};

}  // namespace

std::unique_ptr<Transport> OpenSimulator(sim::Simulator& device, double stepSeconds,
                                         double realTimeFactor) {
  return std::make_unique<SimTransport>(device, stepSeconds, realTimeFactor);
}

}  // namespace penrelief::drivers
