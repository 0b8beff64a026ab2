#include "drivers/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/timer.h"
#include "drivers/grbl_messages.h"
#include "drivers/journal.h"

namespace penrelief::drivers {
namespace {

std::string Fmt(const char* fmt, double a, double b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

StreamLine Added(const std::string& text, bool makesBlock) {
  StreamLine l;
  l.text = text;
  l.makesBlock = makesBlock;
  return l;
}

}  // namespace

std::vector<StreamLine> StreamLines(const GcodeJob& job, int64_t from) {
  std::vector<StreamLine> out;
  out.reserve(job.lines.size() - static_cast<size_t>(from));
  for (size_t i = static_cast<size_t>(from); i < job.lines.size(); ++i) {
    const JobLine& j = job.lines[i];
    JobState before = StateBefore(job, static_cast<int64_t>(i));
    out.push_back({j.text, static_cast<int64_t>(i), j.fileLine, j.makesBlock, before.x, before.y,
                   j.after.x, j.after.y});
  }
  return out;
}

ResumePlan PlanResume(const GcodeJob& job, const machine::MachineProfile& m, int64_t done,
                      int64_t sent, const GrblStatus* status) {
  ResumePlan plan;
  plan.from = done;
  JobState start = StateBefore(job, done);
  plan.x = start.x, plan.y = start.y;
  // A stepper position is off the ideal line by under a step.
  const double tol = std::max(0.02, 1.0 / m.stepsPerMm);
  if (status && status->hasPosition) {
    double px = status->mpos[0] - (status->hasWco ? status->wco[0] : 0.0);
    double py = status->mpos[1] - (status->hasWco ? status->wco[1] : 0.0);
    // The first line at or after `done` whose segment holds the pen's position.
    for (int64_t j = done; j < sent; ++j) {
      const JobLine& line = job.lines[static_cast<size_t>(j)];
      if (!line.makesBlock) continue;
      JobState s = StateBefore(job, j);
      if (SegmentDistance(px, py, s.x, s.y, line.after.x, line.after.y) > tol) continue;
      plan.positionMatched = true;
      if (std::hypot(line.after.x - px, line.after.y - py) <= tol) {
        plan.from = j + 1;
        plan.x = line.after.x, plan.y = line.after.y;
      } else if (std::hypot(s.x - px, s.y - py) <= tol || s.relative || line.after.relative ||
                 line.after.motion >= 2) {  // arcs and relative moves restart whole
        plan.from = j;
        plan.x = s.x, plan.y = s.y;
      } else {
        plan.from = j;
        plan.x = px, plan.y = py;
        plan.midLine = true;
      }
      break;
    }
  }
  JobState st = StateBefore(job, plan.from);
  for (const std::string& l : PenUpLines(m))
    plan.preamble.push_back(Added(l, m.penKind == machine::PenKind::ZAxis && l[0] == 'G'));
  plan.preamble.push_back(Added("G21G90G" + std::to_string(st.wcs), false));
  plan.preamble.push_back(Added(Fmt("G0X%.3fY%.3f", plan.x, plan.y), true));
  plan.preamble.back().x0 = plan.preamble.back().x1 = plan.x;
  plan.preamble.back().y0 = plan.preamble.back().y1 = plan.y;
  if (st.penDown && st.penLine >= 0) {
    // The profile's own pen-down, not the job's line: that may carry XY or be relative.
    for (const std::string& l : PenDownLines(m))
      plan.preamble.push_back(
          Added(l, m.penKind == machine::PenKind::ZAxis && l.rfind("G1", 0) == 0));
  }
  double feed = st.feedMmMin > 0 ? st.feedMmMin : m.drawFeedMmMin;
  char buf[64];
  std::snprintf(buf, sizeof buf, "G1X%.3fY%.3fF%.1f", plan.x, plan.y, feed);
  plan.preamble.push_back(Added(buf, false));
  if (st.motion == 0) plan.preamble.push_back(Added(Fmt("G0X%.3fY%.3f", plan.x, plan.y), false));
  if (st.inches) plan.preamble.push_back(Added("G20", false));
  if (st.relative) plan.preamble.push_back(Added("G91", false));
  return plan;
}

namespace {

// The journal a plot starts from: a fresh one, or on --resume the one beside
// the job, which must be this job's and not finished.
JournalRecord StartJournal(const GcodeJob& job, const PlotOptions& opt) {
  const int64_t total = static_cast<int64_t>(job.lines.size());
  if (!opt.resume) return JournalRecord{job.hash, total, 0, 0};
  std::optional<JournalRecord> rec =
      opt.journalPath.empty() ? std::nullopt : ReadJournal(opt.journalPath);
  if (!rec)
    ThrowUsage(job.path + ": --resume: no journal " + opt.journalPath + " (nothing to resume)");
  if (rec->jobHash != job.hash || rec->jobLines != total)
    ThrowData(job.path + ": the job changed since its journal was written; cannot resume");
  if (rec->done >= total)
    ThrowData(job.path + ": --resume: the journal says the job was plotted to the end");
  return *rec;
}

// Sends one command and requires its ok.
void Require(GrblStreamer& streamer, const PlotOptions& opt, const std::string& line) {
  GrblReply r = streamer.Command(line);
  if (r.kind != ReplyKind::Ok)
    ThrowData(opt.device + ": '" + line + "' was refused: " + r.text +
              (r.kind == ReplyKind::Error ? " (" + GrblErrorMeaning(r.code) + ")" : ""));
}

// Connects; a machine in alarm is unlocked, its position read, the pen lifted
// and only then homed: a homing cycle must not drag a lowered pen across the
// paper, and the position before homing is what locates the stop for --resume.
GrblStatus ConnectAndUnlock(Transport& link, GrblStreamer& streamer, const PlotOptions& opt) {
  auto log = [&](const std::string& s) {
    if (opt.log) opt.log(s);
  };
  GrblStatus status = streamer.Connect(opt.device);
  log("link: " + link.Description());
  if (status.state.rfind("Alarm", 0) == 0) {
    log("device in alarm: $X");
    Require(streamer, opt, "$X");
    status = streamer.QueryStatus();
    if (opt.machine.homing) {
      for (const std::string& l : PenUpLines(opt.machine)) Require(streamer, opt, l);
      const double until = link.Now() + opt.stream.stopTimeoutS;
      while (streamer.QueryStatus().state != "Idle")  // $H is refused while moving
        if (link.Now() > until) ThrowData(opt.device + ": the pen did not lift (never idle)");
      log("homing: $H");
      Require(streamer, opt, "$H");
    }
  }
  log("receive buffer " + std::to_string(streamer.rxBufferBytes()) + " bytes, " +
      (opt.stream.sendAndWait ? "send-and-wait" : "character counting"));
  return status;
}

// A board that reboots when the port opens (DTR) starts at the origin
// wherever the pen is. Without homing its position is lost; resuming would
// draw the rest offset.
void RefuseLostPosition(const GcodeJob& job, const PlotOptions& opt, const JournalRecord& journal,
                        const GrblStatus& status) {
  if (!opt.resume || opt.machine.homing || !status.hasPosition) return;
  const JobState stopAt = StateBefore(job, journal.done);
  const double wx = status.mpos[0] - (status.hasWco ? status.wco[0] : 0.0);
  const double wy = status.mpos[1] - (status.hasWco ? status.wco[1] : 0.0);
  if (std::hypot(wx, wy) < 1e-3 && std::hypot(stopAt.x, stopAt.y) > 1.0)
    ThrowData(opt.device + ": reports the pen at the origin, but the job stopped near " +
              Fmt("(%.3f, %.3f) mm", stopAt.x, stopAt.y) +
              ": the board restarted and lost its position (this machine has no homing). "
              "Jog the pen there, send " +
              Fmt("G92 X%.3f Y%.3f", stopAt.x, stopAt.y) + ", then run --resume again");
}

// On --resume, the plan that puts the machine back where the job left off.
ResumePlan PlanStart(const GcodeJob& job, const PlotOptions& opt, const JournalRecord& journal,
                     const GrblStatus& status) {
  ResumePlan plan =
      PlanResume(job, opt.machine, journal.done, std::max(journal.sent, journal.acked), &status);
  const std::string at =
      plan.from < static_cast<int64_t>(job.lines.size())
          ? "line " + std::to_string(job.lines[static_cast<size_t>(plan.from)].fileLine)
          : std::string("the end of the job");
  if (opt.log)
    opt.log("resume at " + at + Fmt(" from (%.3f, %.3f)", plan.x, plan.y) +
            (plan.midLine ? ", mid-line" : "") +
            (plan.positionMatched ? "" : " (device position not on the job's path)"));
  return plan;
}

// Job lines from the stream's counts, the journal kept from them, and the
// progress the user sees (estimated time and pen-down length per line).
class JobTracker {
 public:
  JobTracker(Transport& link, const GcodeJob& job, const PlotOptions& opt, JournalRecord journal,
             int64_t from, int64_t pre, PlotResult& result)
      : link_(link),
        opt_(opt),
        journal_(journal),
        from_(from),
        pre_(pre),
        total_(static_cast<int64_t>(job.lines.size())),
        result_(result) {
    cumEst_.assign(static_cast<size_t>(total_) + 1, 0.0);
    cumPen_ = cumEst_;
    for (size_t i = 0; i < job.lines.size(); ++i) {
      cumEst_[i + 1] = cumEst_[i] + job.lines[i].seconds;
      cumPen_[i + 1] = cumPen_[i] + job.lines[i].penDownMm;
    }
    if (!opt.journalPath.empty()) {
      result_.jobAcked = std::max(journal_.acked, from);
      result_.jobSent = std::max(journal_.sent, result_.jobAcked);
      result_.jobDone = from;
      WriteNow();
    }
    lastJournal_ = SteadySeconds();
    startClock_ = link.Now();
  }

  // The job's counts from the stream's (`streamLines` lines in all).
  void Count(const StreamResult& s, int64_t streamLines) {
    result_.jobAcked = std::max(journal_.acked, from_ + std::max<int64_t>(0, s.acked - pre_));
    result_.jobSent =
        std::max({journal_.sent, result_.jobAcked, from_ + std::max<int64_t>(0, s.sent - pre_)});
    result_.jobDone = from_ + std::max<int64_t>(0, s.done - pre_);
    if (s.stop == StopKind::Finished && s.done == streamLines)
      result_.jobAcked = result_.jobDone = result_.jobSent = total_;
  }

  void WriteNow() {
    if (opt_.journalPath.empty()) return;
    JournalRecord rec = journal_;
    rec.acked = result_.jobAcked;
    rec.done = std::min(result_.jobDone, result_.jobAcked);
    rec.sent = std::max(result_.jobSent, result_.jobAcked);
    WriteJournal(opt_.journalPath, rec);
  }

  // After each reply: counts, the journal at most every journalEveryS, progress.
  void OnProgress(const StreamResult& s, int64_t streamLines) {
    Count(s, streamLines);
    if (!opt_.journalPath.empty() && SteadySeconds() - lastJournal_ >= opt_.journalEveryS) {
      WriteNow();
      lastJournal_ = SteadySeconds();
    }
    if (opt_.onProgress) opt_.onProgress(Progress(s));
  }

 private:
  PlotProgress Progress(const StreamResult& s) const {
    const int64_t acked = from_ + std::max<int64_t>(0, s.acked - pre_);
    const size_t a = static_cast<size_t>(acked);
    PlotProgress p;
    p.linesAcked = acked;
    p.linesTotal = total_;
    const double est = cumEst_.back();
    p.fraction = est > 0 ? cumEst_[a] / est : 1.0;
    p.penDownMm = cumPen_[a];
    p.penDownTotalMm = cumPen_.back();
    p.elapsedS = link_.Now() - startClock_;
    const double estDone = cumEst_[a] - cumEst_[static_cast<size_t>(from_)];
    const double speed = estDone > 5.0 && p.elapsedS > 0 ? p.elapsedS / estDone : 1.0;
    p.etaS = (est - cumEst_[a]) * speed;
    p.linesPerS = p.elapsedS > 0 ? static_cast<double>(acked - from_) / p.elapsedS : 0.0;
    p.linesDone = std::min(result_.jobDone, total_);
    p.hasStatus = s.hasStatus;
    p.status = s.lastStatus;
    return p;
  }

  Transport& link_;
  const PlotOptions& opt_;
  const JournalRecord journal_;
  const int64_t from_, pre_, total_;
  PlotResult& result_;
  std::vector<double> cumEst_, cumPen_;
  double lastJournal_ = 0, startClock_ = 0;
};

// After an error or an abort the machine is unlocked and the pen lifted.
void LiftAfterStop(GrblStreamer& streamer, const PlotOptions& opt) {
  try {
    if (streamer.QueryStatus().state.rfind("Alarm", 0) == 0) streamer.Command("$X");
    for (const std::string& l : PenUpLines(opt.machine)) streamer.Command(l);
  } catch (const Error& e) {
    if (opt.log) opt.log(std::string("pen up after the stop failed: ") + e.what());
  }
}

}  // namespace

PlotResult PlotJob(Transport& link, const GcodeJob& job, const PlotOptions& opt) {
  PlotResult result;
  const JournalRecord journal = StartJournal(job, opt);
  GrblStreamer streamer(link, opt.stream);
  const GrblStatus status = ConnectAndUnlock(link, streamer, opt);
  result.rxBufferBytes = streamer.rxBufferBytes();
  RefuseLostPosition(job, opt, journal, status);

  std::vector<StreamLine> lines;
  int64_t from = 0;
  if (opt.resume) {
    result.resume = PlanStart(job, opt, journal, status);
    from = result.resume.from;
    lines = result.resume.preamble;
  }
  const int64_t pre = static_cast<int64_t>(lines.size());
  std::vector<StreamLine> rest = StreamLines(job, from);
  lines.insert(lines.end(), rest.begin(), rest.end());
  const int64_t streamLines = static_cast<int64_t>(lines.size());

  JobTracker tracker(link, job, opt, journal, from, pre, result);
  StreamHooks hooks;
  hooks.log = opt.log;
  hooks.onProgress = [&](const StreamResult& s) { tracker.OnProgress(s, streamLines); };
  hooks.interrupted = opt.interrupted;
  hooks.terminated = opt.terminated;
  hooks.askResume = opt.askResume;
  hooks.realtime = opt.realtime;
  result.stream = streamer.Stream(lines, hooks);
  tracker.Count(result.stream, streamLines);
  if (result.stream.failedLine >= 0)
    result.failedFileLine = lines[static_cast<size_t>(result.stream.failedLine)].fileLine;
  tracker.WriteNow();
  if (result.stream.stop == StopKind::DeviceError || result.stream.stop == StopKind::Aborted)
    LiftAfterStop(streamer, opt);
  return result;
}

}  // namespace penrelief::drivers
