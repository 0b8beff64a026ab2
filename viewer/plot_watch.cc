#include "viewer/plot_watch.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "core/timer.h"

namespace penrelief::viewer {
namespace {

class PacedTransport : public drivers::Transport {
 public:
  PacedTransport(drivers::Transport& inner, const std::atomic<double>& factor,
                 std::function<void()> after)
      : inner_(inner), factor_(factor), after_(std::move(after)) {}

  void Write(const uint8_t* data, size_t n) override { inner_.Write(data, n); }
  void Flush() override { inner_.Flush(); }
  void Close() override { inner_.Close(); }
  double Now() const override { return inner_.Now(); }
  // Unpaced (factor 0), the window skips quiet spans as the plain link does.
  double QuietFor() const override { return factor_.load() <= 0 ? inner_.QuietFor() : 0.0; }
  std::string Description() const override {
    return inner_.Description() + ", paced by the window's time keys";
  }

  // Virtual time may run ahead of the wall clock's start by factor x wall
  // seconds; a new factor starts a new reference.
  size_t Read(uint8_t* out, size_t max, double deadline) override {
    for (;;) {
      const double f = factor_.load();
      if (f <= 0) {
        factor0_ = -1;
        return ReadInner(out, max, deadline);
      }
      const double now = inner_.Now();
      if (f != factor0_) factor0_ = f, virtual0_ = now, wall0_ = SteadySeconds();
      const double allowed = virtual0_ + f * (SteadySeconds() - wall0_);
      if (allowed <= now) {
        const double wait = std::min(0.005, (now - allowed) / f + 1e-4);
        std::this_thread::sleep_for(std::chrono::duration<double>(wait));
        if (deadline <= now) return ReadInner(out, max, deadline);
        continue;
      }
      const size_t n = ReadInner(out, max, std::min(deadline, allowed));
      if (n > 0 || inner_.Now() >= deadline - 1e-9) return n;
    }
  }

 private:
  size_t ReadInner(uint8_t* out, size_t max, double deadline) {
    const size_t n = inner_.Read(out, max, deadline);
    if (after_) after_();
    return n;
  }
  drivers::Transport& inner_;
  const std::atomic<double>& factor_;
  std::function<void()> after_;
  double factor0_ = -1, virtual0_ = 0, wall0_ = 0;
};

}  // namespace

std::unique_ptr<drivers::Transport> PaceTransport(drivers::Transport& inner,
                                                  const std::atomic<double>& factor,
                                                  std::function<void()> afterRead) {
  return std::make_unique<PacedTransport>(inner, factor, std::move(afterRead));
}

DeviceReport ToDeviceReport(const drivers::GrblStatus& st) {
  DeviceReport r;
  r.state = st.state;
  r.hasPosition = st.hasPosition;
  r.hasWco = st.hasWco;
  for (int i = 0; i < 3; ++i) r.mpos[i] = st.mpos[i], r.wco[i] = st.wco[i];
  r.blocksFree = st.blocksFree;
  r.bytesFree = st.bytesFree;
  return r;
}

void WatchPlot(drivers::PlotOptions& opt, PlotFeed& feed, PlotControls& controls) {
  auto progress = opt.onProgress;
  opt.onProgress = [&feed, progress](const drivers::PlotProgress& p) {
    feed.Update([&](FeedStatus& s) {
      s.linesAcked = p.linesAcked;
      s.linesDone = p.linesDone;
      s.linesTotal = p.linesTotal;
      s.elapsedS = p.elapsedS;
      s.etaS = p.etaS;
      if (p.hasStatus) {
        s.report = ToDeviceReport(p.status);
        s.hasReport = true;
      }
    });
    if (progress) progress(p);
  };
  auto interrupted = opt.interrupted;
  opt.interrupted = [&controls, interrupted] {
    return controls.abort.load() || (interrupted && interrupted());
  };
  auto ask = opt.askResume;
  opt.askResume = [&controls, ask] { return !controls.abort.load() && ask && ask(); };
  auto realtime = opt.realtime;
  auto held = std::make_shared<bool>(false);
  opt.realtime = [&controls, realtime, held]() -> char {
    const bool want = controls.holdWanted.load();
    if (want != *held) {
      *held = want;
      return want ? '!' : '~';
    }
    return realtime ? realtime() : 0;
  };
}

}  // namespace penrelief::viewer
