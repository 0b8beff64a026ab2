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

bool GrblStreamer::ResetAndAwaitBanner() {
  link_.Write(&kSoftReset, 1);
  std::string text;
  const double until = link_.Now() + opt_.bannerTimeoutS;
  while (ReadLine(text, until))
    if (ParseReply(text).kind == ReplyKind::Banner) return true;
  return false;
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

GrblStatus GrblStreamer::AfterBanner() {
  pending_.clear();
  GrblStatus st = QueryStatus();
  Calibrate(st);
  return st;
}

// Lets a running device finish what an earlier sender queued (a sender killed
// mid-plot leaves up to a planner's worth of moves).
void GrblStreamer::WaitWhileBusy(const std::string& device, GrblStatus st) {
  const double giveUp = link_.Now() + opt_.commandTimeoutS;
  while (st.state == "Run" || st.state == "Jog" || st.state == "Home" ||
         st.state.rfind("Hold:1", 0) == 0) {
    if (Due(giveUp))
      ThrowData(device + ": still busy (" + st.state + ") after " +
                std::to_string(static_cast<int>(opt_.commandTimeoutS)) + " s");
    const double next = link_.Now() + opt_.pollIntervalS;
    std::string line;
    while (ReadLine(line, next)) {
    }
    st = QueryStatus();
  }
}

// The parser's modal state ($G's [GC:...] words); empty when none comes. At
// rest it is that of the last line the device ran (a resume tells the end of
// a drawn stroke from a travel's that ends on the same point).
std::string GrblStreamer::ParserState() {
  link_.Write("$G\n");
  std::string line, modal;
  const double deadline = link_.Now() + opt_.replyTimeoutS;
  while (ReadLine(line, deadline)) {
    if (line.rfind("[GC:", 0) == 0 && line.back() == ']') modal = line.substr(4, line.size() - 5);
    const ReplyKind k = ParseReply(line).kind;
    if (k == ReplyKind::Ok || k == ReplyKind::Error || k == ReplyKind::Alarm) break;
  }
  if (!modal.empty()) Log("parser state: " + modal);
  return modal;
}

// A device that answers '?' is already running (a plotter that stays on while
// senders come and go, or a board that does not reset on DTR): it finishes
// what an earlier sender queued and is then soft-reset from rest, which keeps
// its position (no ALARM:3) and clears any half line left in its buffer. A
// board that resets on opening sends its banner; a silent one gets a reset.
GrblStatus GrblStreamer::Connect(const std::string& device) {
  link_.Write(reinterpret_cast<const uint8_t*>("?"), 1);
  std::string line;
  const double deadline = link_.Now() + opt_.bannerTimeoutS;
  while (ReadLine(line, deadline)) {
    GrblReply r = ParseReply(line);
    if (r.kind == ReplyKind::Banner) {
      Log("banner: " + line);
      return AfterBanner();
    }
    if (r.kind != ReplyKind::Status) continue;
    Log("device already running (" + r.status.state + "): soft reset once it rests");
    WaitWhileBusy(device, r.status);
    const std::string modal = ParserState();
    if (!ResetAndAwaitBanner()) break;
    GrblStatus st = AfterBanner();
    st.modal = modal;
    return st;
  }
  Log("no banner from " + device + ": soft reset");
  if (ResetAndAwaitBanner()) return AfterBanner();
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

// One Stream call: the lines, what is in flight, and the stop, over the
// streamer's link; each step of the loop is a method.
class GrblStreamer::Run {
 public:
  Run(GrblStreamer& s, const std::vector<StreamLine>& lines, const StreamHooks& hooks)
      : s_(s), lines_(lines), hooks_(hooks), total_(static_cast<int64_t>(lines.size())) {}

  StreamResult Go() {
    r_.startTime = s_.link_.Now();
    s_.lastRx_ = r_.startTime;
    nextPoll_ = quietUntil_ = r_.startTime;
    try {
      while (Step()) {
      }
    } catch (const LinkLost& e) {
      StopWith(StopKind::LinkLost, std::string(e.what()) + LastLineRef());
    }
    r_.endTime = s_.link_.Now();
    r_.plannerBlocks = s_.plannerCap_;
    if (hooks_.onProgress) hooks_.onProgress(r_);
    return r_;
  }

 private:
  // One turn of the loop: keys, sending, the end, then a wait for replies.
  bool Step() {
    if (pauseDue_ >= 0 && hooks_.onPause && !AnswerPause()) return false;
    if (!ServeKeys()) return false;
    SendWhatFits();
    if (Drained()) {
      if (stopping_) r_.stop = StopKind::DeviceError;
      return false;
    }
    if (held_) {
      s_.ResetAndAwaitBanner();
      r_.stop = StopKind::DeviceError;
      return false;
    }
    if (stopping_ && s_.Due(stopDeadline_)) {
      r_.stop = StopKind::DeviceError;
      return false;
    }
    return Pump(s_.link_.Now() + WaitStep());
  }

  // Ctrl-C and SIGTERM hold the plot; a real-time byte from the hooks is sent.
  bool ServeKeys() {
    if (hooks_.terminated && hooks_.terminated()) {
      if (!HoldAndAsk(true)) return false;
    } else if (hooks_.interrupted && hooks_.interrupted() && !HoldAndAsk(false)) {
      return false;
    }
    if (const char c = hooks_.realtime ? hooks_.realtime() : 0) {
      s_.link_.Write(reinterpret_cast<const uint8_t*>(&c), 1);
      s_.Log(std::string("real-time ") + c);
    }
    return true;
  }

  // Character counting: lines go while they fit in the device's receive
  // buffer (send-and-wait: while none is in flight), all that fit in one
  // write: a write a line would wake the device a line.
  void SendWhatFits() {
    for (;;) {
      int64_t fits = next_;
      for (int64_t inFlight = bytesInFlight_; !stopping_ && fits < total_; ++fits) {
        const int64_t len = static_cast<int64_t>(lines_[static_cast<size_t>(fits)].text.size()) + 1;
        if (s_.opt_.sendAndWait ? fits > next_ || !inFlight_.empty() : inFlight + len > s_.rx_)
          break;
        inFlight += len;
      }
      if (fits == next_) return;
      // The journal's write-ahead may allow fewer: the rest go in the next write.
      const int64_t count =
          hooks_.beforeSend ? std::clamp(hooks_.beforeSend(next_, fits), next_ + 1, fits) : fits;
      Send(count);
      if (count == fits) return;
    }
  }

  // Stream lines [next_, count) in one write.
  void Send(int64_t count) {
    batch_.clear();
    for (int64_t k = next_; k < count; ++k) (batch_ += lines_[static_cast<size_t>(k)].text) += '\n';
    s_.link_.Write(batch_);  // the state after it: a write that throws sent nothing
    for (; next_ < count; ++next_) {
      inFlight_.push_back(static_cast<int64_t>(lines_[static_cast<size_t>(next_)].text.size()) + 1);
      bytesInFlight_ += inFlight_.back();
    }
    r_.maxBytesInFlight = std::max(r_.maxBytesInFlight, bytesInFlight_);
    r_.sent = next_;
  }

  // Every line answered and the machine idle with its planner empty.
  bool Drained() {
    const bool answered = (r_.acked == total_ || stopping_) && inFlight_.empty();
    if (!answered || !r_.hasStatus || r_.lastStatus.state != "Idle") return false;
    const bool plannerEmpty = r_.lastStatus.blocksFree < 0
                                  ? idleReports_ >= 2
                                  : r_.lastStatus.blocksFree >= s_.plannerCap_;
    if (plannerEmpty) r_.done = r_.acked;
    return plannerEmpty;
  }

  // On a link that knows its device is quiet until an event (QuietFor), the
  // wait and the next poll reach that event, and silence counts from it.
  double WaitStep() {
    const double quiet = s_.link_.QuietFor();
    if (quiet <= s_.opt_.skipQuietOverS) return s_.opt_.pollIntervalS;
    quietUntil_ = std::max(quietUntil_, s_.link_.Now() + quiet);
    return std::max(s_.opt_.pollIntervalS, quiet);
  }

  void StopWith(StopKind kind, const std::string& message) {
    r_.stop = kind;
    r_.message = message;
  }

  std::string LastLineRef() const {
    return r_.acked > 0 ? " after " + LineRef(lines_[static_cast<size_t>(r_.acked - 1)])
                        : std::string(" before the first line");
  }

  // The line that raised an alarm: a soft limit (ALARM:2) is the line the
  // device was checking, the first one not acknowledged; any other alarm
  // comes from the motion under way, the first line not yet done.
  std::string AlarmLineRef(int code) const {
    const int64_t at = code == 2 ? r_.acked : std::min(r_.done, r_.acked);
    if (at < r_.sent && at < total_)
      return " raised by " + LineRef(lines_[static_cast<size_t>(at)]);
    return LastLineRef();
  }

  // `done` must never run ahead of the pen: a resume starts there. GRBL can
  // be Idle for a moment with acknowledged lines not yet started, and a block
  // leaves the planner before its motion ends.
  void UpdateDone(const GrblStatus& st) {
    const bool idle = st.state == "Idle";
    const bool hasBf = st.blocksFree >= 0 && s_.plannerCap_ > 0;
    const bool settled = idle && r_.acked == r_.sent && sentAtIdle_ == r_.sent;
    sentAtIdle_ = idle ? r_.sent : -1;
    if (hasBf && idle && st.blocksFree >= s_.plannerCap_ && r_.acked == r_.sent) {
      r_.done = std::max(r_.done, r_.acked);
    } else if (!hasBf && settled) {
      r_.done = std::max(r_.done, r_.acked);  // two Idle reports with nothing sent between
    } else if (hasBf) {
      DoneFromPlanner(s_.plannerCap_ - st.blocksFree + (idle ? 0 : 1));
    } else if (st.hasPosition) {
      DoneFromPosition(st);
    }
  }

  // The acknowledged lines still in the planner (`inUse` blocks) are not done.
  void DoneFromPlanner(int inUse) {
    int64_t k = r_.acked;
    int counted = 0;
    while (k > r_.done && counted < inUse) {
      --k;
      if (lines_[static_cast<size_t>(k)].makesBlock) ++counted;
    }
    r_.done = std::max(r_.done, k);
  }

  // No Bf: the first unfinished move is the one the reported position lies on.
  void DoneFromPosition(const GrblStatus& st) {
    for (int64_t k = r_.done; k < r_.acked; ++k) {
      const StreamLine& l = lines_[static_cast<size_t>(k)];
      if (!l.makesBlock) continue;
      if (SegmentDistance(st.mpos[0], st.mpos[1], l.x0, l.y0, l.x1, l.y1) <=
          s_.opt_.positionTolMm) {
        r_.done = k;
        return;
      }
    }
  }

  // ok or error:N for the oldest line in flight. An error stops sending; the
  // lines after it already in the device's buffer are held and reset away.
  bool HandleAnswer(const GrblReply& rep, const std::string& text) {
    if (inFlight_.empty()) {
      s_.Log("reply with no line in flight: " + text);
      return true;
    }
    bytesInFlight_ -= inFlight_.front();
    inFlight_.pop_front();
    if (rep.kind == ReplyKind::Error && !stopping_) {
      const StreamLine& bad = lines_[static_cast<size_t>(r_.acked)];
      r_.failedLine = r_.acked;
      r_.code = rep.code;
      r_.message = "device refused " + LineRef(bad) + ": error:" + std::to_string(rep.code) + " (" +
                   GrblErrorMeaning(rep.code) + ")";
      stopping_ = true;
      stopDeadline_ = s_.link_.Now() + s_.opt_.stopTimeoutS;
      if (!inFlight_.empty()) {
        SendHold();
        holding_ = true;
        nextPoll_ = s_.link_.Now();
      }
      return true;
    }
    if (!stopping_) ++r_.acked;
    if (hooks_.onProgress) hooks_.onProgress(r_);
    return true;
  }

  bool HandleStatus(const GrblStatus& st) {
    r_.lastStatus = st;
    r_.hasStatus = true;
    if (st.state.rfind("Alarm", 0) == 0) {
      StopWith(StopKind::Alarm, "device is in alarm state" + LastLineRef());
      return false;
    }
    idleReports_ = st.state == "Idle" && inFlight_.empty() ? idleReports_ + 1 : 0;
    if (RepliesLost(st)) return false;
    if (inFlight_.empty()) s_.Calibrate(st);
    ++reports_;
    idleSinceHold_ = reports_ > reportsBeforeHold_ && st.state == "Idle" ? idleSinceHold_ + 1 : 0;
    if (holding_ && HeldNow(st)) held_ = true;
    UpdateDone(st);
    NotePause(st);
    if (hooks_.onProgress) hooks_.onProgress(r_);
    return true;
  }

  // A feed hold; only a report asked for after it can say it has stopped.
  void SendHold() {
    s_.link_.Write(reinterpret_cast<const uint8_t*>("!"), 1);
    reportsBeforeHold_ = polls_;
  }
  // GRBL reports a '?' that came with the '!' before it acts on the hold
  // (protocol_exec_rt_system), so Idle counts only twice over (a device
  // that ignores a hold at rest).
  bool HeldNow(const GrblStatus& st) const {
    if (reports_ <= reportsBeforeHold_) return false;
    return st.state.rfind("Hold:0", 0) == 0 || idleSinceHold_ >= 2;
  }

  // Idle, with lines unanswered for longer than they can take (their dwells)
  // and the reply timeout: their oks were lost on the link (line noise). GRBL
  // acts on a whole line as soon as it has one, so none is still waiting.
  bool RepliesLost(const GrblStatus& st) {
    if (st.state != "Idle" || inFlight_.empty() || holding_) {
      idleSince_ = -1;
      return false;
    }
    const double now = s_.link_.Now();
    if (idleSince_ < 0) idleSince_ = now;
    double owed = s_.opt_.replyTimeoutS;
    for (int64_t k = r_.acked; k < r_.sent; ++k) owed += lines_[static_cast<size_t>(k)].seconds;
    if (now - idleSince_ < owed) return false;
    StopWith(StopKind::Silent, "device is idle with " + std::to_string(inFlight_.size()) +
                                   " lines unanswered: their replies were lost on the link" +
                                   LastLineRef());
    return true;
  }

  // The device holds at a pause line (M0) it has not answered: it is due for
  // the user, once; every move before it has ended (M0 waits for them).
  void NotePause(const GrblStatus& st) {
    if (stopping_ || st.state.rfind("Hold:0", 0) != 0 || r_.acked >= r_.sent) return;
    if (!lines_[static_cast<size_t>(r_.acked)].pause || r_.acked == pauseSeen_) return;
    pauseDue_ = r_.acked;
    r_.done = std::max(r_.done, r_.acked);
  }

  // The user's answer at a pause: cycle start, or an abort.
  bool AnswerPause() {
    pauseSeen_ = pauseDue_;
    pauseDue_ = -1;
    const StreamLine& at = lines_[static_cast<size_t>(pauseSeen_)];
    const bool go = hooks_.onPause(at);
    s_.lastRx_ = s_.link_.Now();  // the time at the prompt is not the device's silence
    if (go) {
      s_.link_.Write(reinterpret_cast<const uint8_t*>("~"), 1);
      s_.Log("cycle start after the pause at " + LineRef(at));
      return true;
    }
    s_.ResetAndAwaitBanner();
    StopWith(StopKind::Aborted, "aborted by the user at the pause of " + LineRef(at));
    return false;
  }

  // Handles one reply; false when it stops the stream.
  bool Handle(const std::string& text) {
    GrblReply rep = ParseReply(text);
    switch (rep.kind) {
      case ReplyKind::Ok:
      case ReplyKind::Error:
        return HandleAnswer(rep, text);
      case ReplyKind::Alarm:
        r_.code = rep.code;
        StopWith(StopKind::Alarm, "device raised ALARM:" + std::to_string(rep.code) + " (" +
                                      GrblAlarmMeaning(rep.code) + ")" + AlarmLineRef(rep.code));
        return false;
      case ReplyKind::Status:
        return HandleStatus(rep.status);
      case ReplyKind::Banner:
        StopWith(StopKind::DeviceReset, "device reset itself" + LastLineRef());
        return false;
      default:
        s_.Log("device: " + text);
        return true;
    }
  }

  // Sends '?' when due and handles what arrives until `until`; false on a stop.
  bool Pump(double until) {
    const double step = WaitStep();  // before '?' is on the wire
    if (s_.Due(nextPoll_)) {
      s_.link_.Write(reinterpret_cast<const uint8_t*>("?"), 1);
      ++polls_;
      nextPoll_ = s_.link_.Now() + step;
    }
    std::string text;
    const double silentAt = std::max(s_.lastRx_, quietUntil_) + s_.opt_.replyTimeoutS;
    if (s_.ReadLine(text, std::min({until, nextPoll_, silentAt}))) {
      // Every reply already read, before the lines they make room for go in one write.
      bool more = Handle(text);
      while (more && s_.LineWaiting() && s_.ReadLine(text, until)) more = Handle(text);
      return more;
    }
    if (s_.Due(silentAt)) {
      StopWith(StopKind::Silent, "device stopped answering (no reply in " +
                                     std::to_string(static_cast<int>(s_.opt_.replyTimeoutS)) +
                                     " s)" + LastLineRef());
      return false;
    }
    return true;
  }

  // Feed hold, then pen up, then the user's choice (none when terminated);
  // false on abort or a stop.
  bool HoldAndAsk(bool terminated) {
    Transport& link = s_.link_;
    SendHold();
    s_.Log("feed hold");
    const double deadline = link.Now() + s_.opt_.stopTimeoutS;
    while (!(r_.hasStatus && HeldNow(r_.lastStatus) && link.Now() < deadline)) {
      if (s_.Due(deadline)) break;
      if (!Pump(link.Now() + s_.opt_.pollIntervalS)) return false;
    }
    link.Write(&kSpindleStopOverride, 1);  // servo pens: spindle stop lifts the pen
    s_.Log("pen up (spindle stop override)");
    const bool resume = !terminated && hooks_.askResume && hooks_.askResume();
    s_.lastRx_ = link.Now();  // the time at the prompt is not the device's silence
    if (resume) {
      link.Write(reinterpret_cast<const uint8_t*>("~"), 1);
      s_.Log("resumed");
      return true;
    }
    s_.ResetAndAwaitBanner();
    StopWith(StopKind::Aborted,
             (terminated ? "ended by SIGTERM" : "aborted by the user") + LastLineRef());
    return false;
  }

  GrblStreamer& s_;
  const std::vector<StreamLine>& lines_;
  const StreamHooks& hooks_;
  const int64_t total_;
  StreamResult r_;
  std::deque<int64_t> inFlight_;  // byte counts of sent, unanswered lines
  int64_t bytesInFlight_ = 0, next_ = 0;
  std::string batch_;                    // the lines one write sends
  bool stopping_ = false;                // an error came: send nothing more
  bool holding_ = false, held_ = false;  // ... and lines after it were in flight: hold, reset
  int idleReports_ = 0;
  double nextPoll_ = 0, stopDeadline_ = 0, quietUntil_ = 0;
  int64_t sentAtIdle_ = -1;
  int64_t polls_ = 0, reports_ = 0, reportsBeforeHold_ = 0;  // '?' sent, status reports read
  int idleSinceHold_ = 0;
  double idleSince_ = -1;                   // Idle with lines unanswered since
  int64_t pauseDue_ = -1, pauseSeen_ = -1;  // the pause line the device holds at; the last asked
};

StreamResult GrblStreamer::Stream(const std::vector<StreamLine>& lines, const StreamHooks& hooks) {
  if (hooks.log) log_ = hooks.log;
  return Run(*this, lines, hooks).Go();
}

}  // namespace penrelief::drivers
