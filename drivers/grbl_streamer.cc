#include "drivers/grbl_streamer.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "drivers/gcode_job.h"
#include "drivers/grbl_messages.h"

namespace penrelief::drivers {
namespace {

constexpr uint8_t kSoftReset = 0x18;
constexpr uint8_t kSpindleStopOverride = 0x9e;

std::string LineRef(const StreamLine& l) {
  if (l.jobIndex < 0) return "resume line '" + l.text + "'";
  return "line " + std::to_string(l.fileLine) + " '" + l.text + "'";
}

bool IsHeld(const std::string& state) {
  return state.rfind("Hold:0", 0) == 0 || state == "Idle";
}

}  // namespace

GrblStreamer::GrblStreamer(Transport& link, StreamOptions options)
    : link_(link), opt_(options), rx_(options.rxBufferBytes) {}

// A reply line longer than this is noise, not GRBL: keep only its tail.
constexpr size_t kMaxPendingBytes = 4096;

bool GrblStreamer::Due(double t) const {
  return link_.Now() >= t - 1e-6;
}

void GrblStreamer::Log(const std::string& s) const {
  if (log_) log_(s);
}

bool GrblStreamer::ReadLine(std::string& line, double deadline) {
  for (;;) {
    size_t nl = pending_.find('\n');
    while (nl != std::string::npos) {
      line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (!line.empty()) return true;
      nl = pending_.find('\n');
    }
    if (Due(deadline)) return false;  // a chatty device must not keep a wait alive
    uint8_t buf[256];
    size_t n = link_.Read(buf, sizeof buf, deadline);
    if (n == 0) return false;
    lastRx_ = link_.Now();
    pending_.append(reinterpret_cast<const char*>(buf), n);
    if (pending_.size() > kMaxPendingBytes) pending_.erase(0, pending_.size() - kMaxPendingBytes);
  }
}

void GrblStreamer::ResetAndAwaitBanner() {
  link_.Write(&kSoftReset, 1);
  std::string text;
  const double until = link_.Now() + opt_.bannerTimeoutS;
  while (ReadLine(text, until))
    if (ParseReply(text).kind == ReplyKind::Banner) break;
}

void GrblStreamer::Calibrate(const GrblStatus& st) {
  if (st.state != "Idle" || st.blocksFree < 0) return;
  if (plannerCap_ < 0) Log("device planner: " + std::to_string(st.blocksFree) + " blocks free");
  plannerCap_ = std::max(plannerCap_, st.blocksFree);
  if (opt_.useReportedBuffer && st.bytesFree > 0 && st.bytesFree != rx_) {
    Log("device receive buffer: " + std::to_string(st.bytesFree) + " bytes (Bf:)");
    rx_ = st.bytesFree;
  }
}

GrblStatus GrblStreamer::Connect(const std::string& device) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (attempt == 1) {
      Log("no banner from " + device + ": soft reset");
      link_.Write(&kSoftReset, 1);
    }
    double deadline = link_.Now() + opt_.bannerTimeoutS;
    std::string line;
    while (ReadLine(line, deadline)) {
      GrblReply r = ParseReply(line);
      if (r.kind == ReplyKind::Banner) {
        Log("banner: " + line);
        pending_.clear();
        GrblStatus st = QueryStatus();
        Calibrate(st);
        return st;
      }
    }
  }
  ThrowData(device + ": no GRBL banner after a soft reset (waited " +
            std::to_string(static_cast<int>(2 * opt_.bannerTimeoutS)) +
            " s): is it a GRBL plotter at this baud rate?");
}

GrblStatus GrblStreamer::QueryStatus() {
  link_.Write(reinterpret_cast<const uint8_t*>("?"), 1);
  double deadline = link_.Now() + opt_.replyTimeoutS;
  std::string line;
  while (ReadLine(line, deadline)) {
    GrblReply r = ParseReply(line);
    if (r.kind == ReplyKind::Status) return r.status;
  }
  ThrowData("device does not answer status requests ('?') within " +
            std::to_string(static_cast<int>(opt_.replyTimeoutS)) + " s");
}

GrblReply GrblStreamer::Command(const std::string& text) {
  link_.Write(text + "\n");
  double deadline = link_.Now() + opt_.replyTimeoutS;
  const double giveUp = link_.Now() + opt_.commandTimeoutS;
  std::string line;
  for (;;) {
    // Long commands ($H) keep the device busy: status replies show it is alive.
    double pollAt = link_.Now() + opt_.pollIntervalS;
    if (!ReadLine(line, std::min(deadline, pollAt))) {
      if (Due(giveUp))
        ThrowData("device did not finish '" + text + "' within " +
                  std::to_string(static_cast<int>(opt_.commandTimeoutS)) + " s");
      if (Due(deadline))
        ThrowData("device gave no reply to '" + text + "' within " +
                  std::to_string(static_cast<int>(opt_.replyTimeoutS)) + " s");
      link_.Write(reinterpret_cast<const uint8_t*>("?"), 1);
      continue;
    }
    deadline = lastRx_ + opt_.replyTimeoutS;
    GrblReply r = ParseReply(line);
    if (r.kind == ReplyKind::Ok || r.kind == ReplyKind::Error || r.kind == ReplyKind::Alarm)
      return r;
  }
}

StreamResult GrblStreamer::Stream(const std::vector<StreamLine>& lines, const StreamHooks& hooks) {
  log_ = hooks.log;
  StreamResult r;
  const int64_t total = static_cast<int64_t>(lines.size());
  std::deque<int64_t> inFlight;  // byte counts of sent, unanswered lines
  int64_t bytesInFlight = 0;
  int64_t next = 0;
  bool stopping = false;                  // an error came: send nothing more
  int64_t pauseDue = -1, pauseSeen = -1;  // the pause line the device holds at, and the last asked
  bool holding = false, held = false;     // ... and lines after it were in flight: hold, reset
  int idleReports = 0;
  r.startTime = link_.Now();
  lastRx_ = r.startTime;
  double nextPoll = r.startTime;
  double stopDeadline = 0;
  // On a link that knows its device is quiet until an event (QuietFor), the
  // wait and the next poll reach that event, and silence counts from it.
  double quietUntil = r.startTime;
  auto waitStep = [&]() {
    const double quiet = link_.QuietFor();
    if (quiet <= opt_.skipQuietOverS) return opt_.pollIntervalS;
    quietUntil = std::max(quietUntil, link_.Now() + quiet);
    return std::max(opt_.pollIntervalS, quiet);
  };

  auto stopWith = [&](StopKind kind, const std::string& message) {
    r.stop = kind;
    r.message = message;
  };
  auto lastLineRef = [&]() {
    return r.acked > 0 ? " after " + LineRef(lines[static_cast<size_t>(r.acked - 1)])
                       : std::string(" before the first line");
  };
  // The line that raised an alarm: a soft limit (ALARM:2) is the line the
  // device was checking, the first one not acknowledged; any other alarm
  // comes from the motion under way, the first line not yet done.
  auto alarmLineRef = [&](int code) {
    const int64_t at = code == 2 ? r.acked : std::min(r.done, r.acked);
    if (at < r.sent && at < static_cast<int64_t>(lines.size()))
      return " raised by " + LineRef(lines[static_cast<size_t>(at)]);
    return lastLineRef();
  };
  // `done` must never run ahead of the pen: a resume starts there. GRBL can
  // be Idle for a moment with acknowledged lines not yet started, and a block
  // leaves the planner before its motion ends.
  int64_t sentAtIdle = -1;
  auto updateDone = [&](const GrblStatus& st) {
    const bool idle = st.state == "Idle";
    const bool hasBf = st.blocksFree >= 0 && plannerCap_ > 0;
    const bool settled = idle && r.acked == r.sent && sentAtIdle == r.sent;
    sentAtIdle = idle ? r.sent : -1;
    if (hasBf && idle && st.blocksFree >= plannerCap_ && r.acked == r.sent) {
      r.done = std::max(r.done, r.acked);
    } else if (!hasBf && settled) {
      r.done = std::max(r.done, r.acked);  // two Idle reports with nothing sent between
    } else if (hasBf) {
      int inUse = plannerCap_ - st.blocksFree + (idle ? 0 : 1);
      int64_t k = r.acked;
      int counted = 0;
      while (k > r.done && counted < inUse) {
        --k;
        if (lines[static_cast<size_t>(k)].makesBlock) ++counted;
      }
      r.done = std::max(r.done, k);
    } else if (st.hasPosition) {
      // No Bf: the first unfinished move is the one the reported position lies on.
      for (int64_t k = r.done; k < r.acked; ++k) {
        const StreamLine& l = lines[static_cast<size_t>(k)];
        if (!l.makesBlock) continue;
        if (SegmentDistance(st.mpos[0], st.mpos[1], l.x0, l.y0, l.x1, l.y1) <= opt_.positionTolMm) {
          r.done = k;
          break;
        }
      }
    }
  };
  // Handles one reply; returns false when it stops the stream.
  auto handle = [&](const std::string& text) -> bool {
    GrblReply rep = ParseReply(text);
    switch (rep.kind) {
      case ReplyKind::Ok:
      case ReplyKind::Error: {
        if (inFlight.empty()) {
          Log("reply with no line in flight: " + text);
          return true;
        }
        bytesInFlight -= inFlight.front();
        inFlight.pop_front();
        if (rep.kind == ReplyKind::Error && !stopping) {
          const StreamLine& bad = lines[static_cast<size_t>(r.acked)];
          r.failedLine = r.acked;
          r.code = rep.code;
          r.message = "device refused " + LineRef(bad) + ": error:" + std::to_string(rep.code) +
                      " (" + GrblErrorMeaning(rep.code) + ")";
          stopping = true;
          stopDeadline = link_.Now() + opt_.stopTimeoutS;
          if (!inFlight.empty()) {
            // Lines after the bad one are already in the device's buffer:
            // hold, then reset, so none of them runs.
            link_.Write(reinterpret_cast<const uint8_t*>("!"), 1);
            holding = true;
            nextPoll = link_.Now();
          }
          return true;
        }
        if (!stopping) ++r.acked;
        if (hooks.onProgress) hooks.onProgress(r);
        return true;
      }
      case ReplyKind::Alarm:
        r.code = rep.code;
        stopWith(StopKind::Alarm, "device raised ALARM:" + std::to_string(rep.code) + " (" +
                                      GrblAlarmMeaning(rep.code) + ")" + alarmLineRef(rep.code));
        return false;
      case ReplyKind::Status:
        r.lastStatus = rep.status;
        r.hasStatus = true;
        if (rep.status.state.rfind("Alarm", 0) == 0) {
          stopWith(StopKind::Alarm, "device is in alarm state" + lastLineRef());
          return false;
        }
        idleReports = rep.status.state == "Idle" && inFlight.empty() ? idleReports + 1 : 0;
        if (inFlight.empty()) Calibrate(rep.status);
        if (holding && IsHeld(rep.status.state)) held = true;
        updateDone(rep.status);
        if (!stopping && rep.status.state.rfind("Hold:0", 0) == 0 && r.acked < r.sent &&
            lines[static_cast<size_t>(r.acked)].pause && r.acked != pauseSeen) {
          pauseDue = r.acked;
          r.done = std::max(r.done, r.acked);  // M0 waits for every move before it to end
        }
        if (hooks.onProgress) hooks.onProgress(r);
        return true;
      case ReplyKind::Banner:
        stopWith(StopKind::DeviceReset, "device reset itself" + lastLineRef());
        return false;
      default:
        Log("device: " + text);
        return true;
    }
  };
  // Sends '?' when due and handles what arrives until `until`; false on a stop.
  auto pump = [&](double until) -> bool {
    const double step = waitStep();  // before '?' is on the wire
    if (Due(nextPoll)) {
      link_.Write(reinterpret_cast<const uint8_t*>("?"), 1);
      nextPoll = link_.Now() + step;
    }
    std::string text;
    const double silentAt = std::max(lastRx_, quietUntil) + opt_.replyTimeoutS;
    if (ReadLine(text, std::min({until, nextPoll, silentAt}))) return handle(text);
    if (Due(silentAt)) {
      stopWith(StopKind::Silent, "device stopped answering (no reply in " +
                                     std::to_string(static_cast<int>(opt_.replyTimeoutS)) + " s)" +
                                     lastLineRef());
      return false;
    }
    return true;
  };
  // Feed hold, then pen up, then the user's choice (none when terminated);
  // false on abort or a stop.
  auto holdAndAsk = [&](bool terminated) -> bool {
    link_.Write(reinterpret_cast<const uint8_t*>("!"), 1);
    Log("feed hold");
    double deadline = link_.Now() + opt_.stopTimeoutS;
    while (!(r.hasStatus && IsHeld(r.lastStatus.state) && link_.Now() < deadline)) {
      if (Due(deadline)) break;
      if (!pump(link_.Now() + opt_.pollIntervalS)) return false;
    }
    link_.Write(&kSpindleStopOverride, 1);  // servo pens: spindle stop lifts the pen
    Log("pen up (spindle stop override)");
    bool resume = !terminated && hooks.askResume && hooks.askResume();
    lastRx_ = link_.Now();  // the time at the prompt is not the device's silence
    if (resume) {
      link_.Write(reinterpret_cast<const uint8_t*>("~"), 1);
      Log("resumed");
      return true;
    }
    ResetAndAwaitBanner();
    stopWith(StopKind::Aborted,
             (terminated ? "ended by SIGTERM" : "aborted by the user") + lastLineRef());
    return false;
  };

  // The device holds at a pause line: the user's answer resumes or aborts.
  auto answerPause = [&]() -> bool {
    pauseSeen = pauseDue;
    pauseDue = -1;
    const bool go = hooks.onPause(lines[static_cast<size_t>(pauseSeen)]);
    lastRx_ = link_.Now();  // the time at the prompt is not the device's silence
    if (go) {
      link_.Write(reinterpret_cast<const uint8_t*>("~"), 1);
      Log("cycle start after the pause at " + LineRef(lines[static_cast<size_t>(pauseSeen)]));
      return true;
    }
    ResetAndAwaitBanner();
    stopWith(StopKind::Aborted, "aborted by the user at the pause of " +
                                    LineRef(lines[static_cast<size_t>(pauseSeen)]));
    return false;
  };

  try {
    for (;;) {
      if (pauseDue >= 0 && hooks.onPause && !answerPause()) break;
      if (hooks.terminated && hooks.terminated()) {
        if (!holdAndAsk(true)) break;
      } else if (hooks.interrupted && hooks.interrupted() && !holdAndAsk(false)) {
        break;
      }
      if (const char c = hooks.realtime ? hooks.realtime() : 0) {
        link_.Write(reinterpret_cast<const uint8_t*>(&c), 1);
        Log(std::string("real-time ") + c);
      }
      while (!stopping && next < total) {
        int64_t len = static_cast<int64_t>(lines[static_cast<size_t>(next)].text.size()) + 1;
        if (opt_.sendAndWait ? !inFlight.empty() : bytesInFlight + len > rx_) break;
        link_.Write(lines[static_cast<size_t>(next)].text + "\n");
        inFlight.push_back(len);
        bytesInFlight += len;
        r.maxBytesInFlight = std::max(r.maxBytesInFlight, bytesInFlight);
        r.sent = ++next;
      }
      bool drained = (r.acked == total || stopping) && inFlight.empty();
      if (drained && r.hasStatus && r.lastStatus.state == "Idle") {
        bool plannerEmpty =
            r.lastStatus.blocksFree < 0 ? idleReports >= 2 : r.lastStatus.blocksFree >= plannerCap_;
        if (plannerEmpty) {
          r.done = r.acked;
          if (stopping) r.stop = StopKind::DeviceError;
          break;
        }
      }
      if (held) {
        ResetAndAwaitBanner();
        r.stop = StopKind::DeviceError;
        break;
      }
      if (stopping && Due(stopDeadline)) {
        r.stop = StopKind::DeviceError;
        break;
      }
      if (!pump(link_.Now() + waitStep())) break;
    }
  } catch (const LinkLost& e) {
    stopWith(StopKind::LinkLost, std::string(e.what()) + lastLineRef());
  }
  r.endTime = link_.Now();
  if (hooks.onProgress) hooks.onProgress(r);
  return r;
}

}  // namespace penrelief::drivers
