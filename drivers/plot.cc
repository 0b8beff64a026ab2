#include "drivers/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <unordered_map>

#include "core/color.h"
#include "core/format.h"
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
    out.push_back({j.text, static_cast<int64_t>(i), j.fileLine, j.makesBlock, j.pause, before.x,
                   before.y, j.after.x, j.after.y, j.seconds});
  }
  return out;
}

std::string PenPrompt(const machine::Pen& pen) {
  return "insert pen '" + pen.name + "' (" + FormatNumber(pen.widthMm) + " mm, " +
         HexColor(pen.color) + "), then press Enter";
}

namespace {

// Where the device stands, in work coordinates and in its own steps.
struct StopPosition {
  double x = 0, y = 0;    // work mm
  double wx = 0, wy = 0;  // the work offset (WCO) the device reported, 0 without one
  double mx = 0, my = 0;  // machine mm, as reported (the step count at 3 decimals)
};

// A position in whole steps, as GRBL's planner rounds a target.
long long Steps(double mm, double stepsPerMm) {
  return std::llround(mm * stepsPerMm);
}

// How far a stepper position may lie off the ideal line: under a step.
double StopToleranceMm(double stepsPerMm) {
  return std::max(0.02, 1.0 / stepsPerMm);
}

// A line ends where the device stands: its end rounded to whole steps is the
// reported machine position.
bool EndsOnSteps(const JobLine& line, const StopPosition& p, double stepsPerMm) {
  auto steps = [&](double mm) { return static_cast<double>(Steps(mm, stepsPerMm)) / stepsPerMm; };
  return std::fabs(steps(line.after.x + p.wx) - p.mx) <= 6e-4 &&
         std::fabs(steps(line.after.y + p.wy) - p.my) <= 6e-4;
}

// The device's parser state ($G) could be that after line `j` or a line after
// it that does not move (M5, G4): the motion mode, and a servo pen's M3/M5.
bool ModalAgrees(const GcodeJob& job, int64_t j, const std::string& modal, bool servo) {
  if (modal.empty()) return true;
  std::istringstream words(modal);
  int motion = -1, spindle = -1;
  for (std::string w; words >> w;) {
    if (w == "G0" || w == "G1" || w == "G2" || w == "G3") motion = w[1] - '0';
    if (w == "M3" || w == "M4") spindle = 1;
    if (w == "M5") spindle = 0;
  }
  for (size_t k = static_cast<size_t>(j); k < job.lines.size(); ++k) {
    if (k > static_cast<size_t>(j) && job.lines[k].makesBlock) break;
    const JobState& s = job.lines[k].after;
    if ((motion < 0 || s.motion == motion) &&
        (!servo || spindle < 0 || s.penDown == (spindle == 1)))
      return true;
  }
  return false;
}

// With the queue run out, the device rests at the end of the last line it
// received, at or after `ran` - 1: the first such line ending on its steps
// (else within `tol`) in the parser state the device reports. Earlier lines
// may pass the same point (a stroke drawn there and back, a closed loop and
// the travel to its start); resuming at them would draw them twice.
int64_t LastLineRun(const GcodeJob& job, const machine::MachineProfile& m, int64_t done,
                    int64_t ran, int64_t sent, const StopPosition& p, const std::string& modal,
                    double tol) {
  const int64_t from = std::max(done, ran - 1);
  const bool servo = m.penKind != machine::PenKind::ZAxis;
  for (int pass = 0; pass < 2; ++pass)
    for (int64_t j = from; j < sent; ++j) {
      const JobLine& line = job.lines[static_cast<size_t>(j)];
      if (!line.makesBlock) continue;
      if ((pass == 0 ? EndsOnSteps(line, p, m.stepsPerMm)
                     : std::hypot(line.after.x - p.x, line.after.y - p.y) <= tol) &&
          ModalAgrees(job, j, modal, servo))
        return j;
    }
  return -1;
}

// The first line at or after `done` whose segment holds the device's position.
void LocateOnPath(const GcodeJob& job, int64_t done, int64_t sent, const StopPosition& p,
                  double tol, ResumePlan& plan) {
  for (int64_t j = done; j < sent; ++j) {
    const JobLine& line = job.lines[static_cast<size_t>(j)];
    if (!line.makesBlock) continue;
    JobState s = StateBefore(job, j);
    if (SegmentDistance(p.x, p.y, s.x, s.y, line.after.x, line.after.y) > tol) continue;
    plan.positionMatched = true;
    if (std::hypot(line.after.x - p.x, line.after.y - p.y) <= tol) {
      plan.from = j + 1;
      plan.x = line.after.x, plan.y = line.after.y;
    } else if (std::hypot(s.x - p.x, s.y - p.y) <= tol || s.relative || line.after.relative ||
               line.after.motion >= 2) {  // arcs and relative moves restart whole
      plan.from = j;
      plan.x = s.x, plan.y = s.y;
    } else {
      plan.from = j;
      plan.x = p.x, plan.y = p.y;
      plan.midLine = true;
    }
    return;
  }
}

// The resume's start from the device's position: the end of the last line
// it ran where its queue ran out, else the line its position lies on.
void LocateStop(const GcodeJob& job, const machine::MachineProfile& m, int64_t done, int64_t ran,
                int64_t sent, const GrblStatus& status, ResumePlan& plan) {
  StopPosition p;
  p.mx = status.mpos[0], p.my = status.mpos[1];
  if (status.hasWco) p.wx = status.wco[0], p.wy = status.wco[1];
  p.x = p.mx - p.wx, p.y = p.my - p.wy;
  const double tol = StopToleranceMm(m.stepsPerMm);
  const int64_t last = ran >= 0 ? LastLineRun(job, m, done, ran, sent, p, status.modal, tol) : -1;
  if (last < 0) return LocateOnPath(job, done, sent, p, tol, plan);
  const JobLine& line = job.lines[static_cast<size_t>(last)];
  plan.positionMatched = true;
  plan.from = last + 1;
  plan.x = line.after.x, plan.y = line.after.y;
}

}  // namespace

ResumePlan PlanResume(const GcodeJob& job, const machine::MachineProfile& profile, int64_t done,
                      int64_t ran, int64_t sent, const GrblStatus* status) {
  // The pen of the part the resume starts in: its dwells lift and lower it.
  const machine::JobPen* jobPen = PenAt(job, done);
  const int penIndex = jobPen ? machine::FindPen(profile, jobPen->pen.name) : -1;
  const machine::MachineProfile m =
      penIndex >= 0 ? machine::ForPen(profile, static_cast<size_t>(penIndex)) : profile;
  ResumePlan plan;
  plan.from = done;
  JobState start = StateBefore(job, done);
  plan.x = start.x, plan.y = start.y;
  if (status && status->hasPosition) LocateStop(job, m, done, ran, sent, *status, plan);
  // A pen change's pause: the pen is asked for before resuming.
  if (plan.from < static_cast<int64_t>(job.lines.size()) &&
      job.lines[static_cast<size_t>(plan.from)].pause && !job.parts.empty())
    ++plan.from;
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

bool AlarmLosesPosition(int code) {
  return code == 1 || code == 3 || (code >= 6 && code <= 9);
}

std::string LostPositionAdvice(const GcodeJob& job, const std::string& device, int fromFileLine) {
  return "its position is lost and this machine has no homing: re-zero the pen (jog it to the "
         "job's origin and send G10 L20 P1 X0 Y0), then `penrelief plot " +
         (job.plotArgs.empty() ? job.path : job.plotArgs) + " --port " + device +
         " --resume --from-line " + std::to_string(fromFileLine) + "` continues";
}

namespace {

// The file line a --from-line resume would start at: the first not known done.
int FromFileLine(const GcodeJob& job, int64_t done) {
  const size_t at = std::min(static_cast<size_t>(std::max<int64_t>(0, done)), job.lines.size() - 1);
  return job.lines[at].fileLine;
}

// GRBL's stepper segment buffer (SEGMENT_BUFFER_SIZE): a block leaves the
// planner when its last segment is prepared, up to this many moves before it ends.
constexpr int kSegmentBlocks = 6;

// The first job line that may have been moving at an alarm: the acknowledged
// moves still in the planner (its size as the device reports it, else as the
// profile says), or in the stepper's segments, are the last planner + segment
// blocks of them; every line before those had ended.
int64_t FirstMaybeMoving(const GcodeJob& job, const machine::MachineProfile& m,
                         const PlotResult& r) {
  const int planner = r.stream.plannerBlocks > 0 ? r.stream.plannerBlocks : m.plannerBlocks;
  int64_t k = std::min<int64_t>(r.jobAcked, static_cast<int64_t>(job.lines.size()));
  for (int blocks = planner + kSegmentBlocks; k > r.jobDone && blocks > 0;)
    if (job.lines[static_cast<size_t>(--k)].makesBlock) --blocks;
  return std::max(r.jobDone, k);
}

// The line the machine stopped in at an alarm: where its step count (the
// position it reports, whatever it lost to the alarm) lies on the job's path
// among the lines that may have been moving (an earlier line through the same
// point had ended); the first line not known done without it.
int StoppedAtFileLine(GrblStreamer& streamer, const GcodeJob& job, const PlotOptions& opt,
                      const PlotResult& r) {
  try {
    const GrblStatus st = streamer.QueryStatus();
    const ResumePlan plan = PlanResume(job, opt.machine, FirstMaybeMoving(job, opt.machine, r), -1,
                                       std::max(r.jobSent, r.jobAcked), &st);
    if (plan.positionMatched) return FromFileLine(job, plan.from);
  } catch (const Error& e) {
    if (opt.log) opt.log(std::string("no position after the alarm: ") + e.what());
  }
  return FromFileLine(job, r.jobDone);
}

// --from-line N: the journal moved to that line; the machine is trusted again.
JournalRecord FromLine(const GcodeJob& job, const PlotOptions& opt, JournalRecord rec) {
  const auto at = std::find_if(job.lines.begin(), job.lines.end(),
                               [&](const JobLine& l) { return l.fileLine >= opt.fromFileLine; });
  if (at == job.lines.end())
    ThrowUsage(job.path + ": --from-line " + std::to_string(opt.fromFileLine) +
               ": the job has no G-code line there or after it");
  rec.done = at - job.lines.begin();
  rec.acked = rec.done;  // the user's line: none after it is known to have run
  rec.sent = std::max(rec.sent, rec.acked);
  rec.alarm = rec.alarmLine = 0;
  rec.flushed = true;
  return rec;
}

// The journal a plot starts from: a fresh one, or on --resume the one beside
// the job, which must be this job's and not finished, and not stopped by an
// alarm that lost the position (unless --from-line says where to go on).
JournalRecord StartJournal(const GcodeJob& job, const PlotOptions& opt) {
  const int64_t total = static_cast<int64_t>(job.lines.size());
  if (!opt.resume) return JournalRecord{job.hash, total, 0, 0};
  std::optional<JournalRecord> rec =
      opt.journalPath.empty() ? std::nullopt : ReadJournal(opt.journalPath);
  if (!rec)
    ThrowUsage(job.path + ": --resume: no journal " + opt.journalPath + " (nothing to resume)");
  if (rec->jobHash != job.hash || rec->jobLines != total)
    ThrowData(job.path + ": the job changed since its journal was written; cannot resume");
  if (opt.fromFileLine > 0) return FromLine(job, opt, *rec);
  if (rec->flushed) rec->acked = rec->done;  // the lines after `done` may never have run
  if (rec->done >= total)
    ThrowData(job.path + ": --resume: the journal says the job was plotted to the end");
  if (AlarmLosesPosition(rec->alarm) && !opt.machine.homing)
    ThrowData(job.path + ": --resume: the plot was stopped by ALARM:" + std::to_string(rec->alarm) +
              " (" + GrblAlarmMeaning(rec->alarm) + "); " +
              LostPositionAdvice(job, opt.device, rec->alarmLine));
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
GrblStatus ConnectAndUnlock(Transport& link, GrblStreamer& streamer, const GcodeJob& job,
                            const JournalRecord& journal, const PlotOptions& opt) {
  auto log = [&](const std::string& s) {
    if (opt.log) opt.log(s);
  };
  GrblStatus status = streamer.Connect(opt.device);
  log("link: " + link.Description());
  if (status.state.rfind("Alarm", 0) == 0) {
    // Without homing, an alarm the journal does not explain (a reset while
    // it moved, say) leaves the position unknown: no resume without --from-line.
    if (opt.resume && !opt.machine.homing && opt.fromFileLine == 0)
      ThrowData(opt.device + ": is in alarm, so it was stopped while it moved; " +
                LostPositionAdvice(job, opt.device, FromFileLine(job, journal.done)));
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
  if (!opt.resume || opt.machine.homing || !status.hasPosition || opt.fromFileLine > 0) return;
  const JobState stopAt = StateBefore(job, journal.done);
  const double wx = status.mpos[0] - (status.hasWco ? status.wco[0] : 0.0);
  const double wy = status.mpos[1] - (status.hasWco ? status.wco[1] : 0.0);
  if (!(std::hypot(wx, wy) < 1e-3 && std::hypot(stopAt.x, stopAt.y) > 1.0)) return;
  // A line the device may have run after `done` that ends at the origin (the
  // job's last travel home, say) explains the position: nothing was lost.
  const int64_t end = std::min<int64_t>(static_cast<int64_t>(job.lines.size()),
                                        std::max(journal.sent, journal.acked));
  for (int64_t k = journal.done; k < end; ++k) {
    const JobState& after = job.lines[static_cast<size_t>(k)].after;
    if (std::hypot(after.x, after.y) < 1e-3) return;
  }
  ThrowData(opt.device + ": reports the pen at the origin, but the job stopped near " +
            Fmt("(%.3f, %.3f) mm", stopAt.x, stopAt.y) +
            ": the board restarted and lost its position (this machine has no homing). "
            "Jog the pen there, send " +
            Fmt("G92 X%.3f Y%.3f", stopAt.x, stopAt.y) + ", then run --resume again");
}

// On --resume, the plan that puts the machine back where the job left off.
ResumePlan PlanStart(const GcodeJob& job, const PlotOptions& opt, const JournalRecord& journal,
                     const GrblStatus& status) {
  ResumePlan plan = PlanResume(job, opt.machine, journal.done,
                               journal.flushed ? -1 : std::max(journal.acked, journal.written),
                               std::max(journal.sent, journal.acked), &status);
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

// For each job line, the latest earlier line ending on the same step with
// motion between (-1: none): a device resting there after either is the same
// to a resume, which must not be left to choose.
std::vector<int64_t> SameEndBefore(const GcodeJob& job, double stepsPerMm) {
  std::vector<int64_t> out(job.lines.size(), -1);
  std::unordered_map<uint64_t, std::pair<int64_t, double>> last;  // step -> line, path to it
  const double still = StopToleranceMm(stepsPerMm);
  double path = 0, x = 0, y = 0;
  for (size_t k = 0; k < job.lines.size(); ++k) {
    const JobLine& l = job.lines[k];
    if (!l.makesBlock) continue;
    path += std::hypot(l.after.x - x, l.after.y - y);
    x = l.after.x, y = l.after.y;
    const uint64_t key = (static_cast<uint64_t>(Steps(x, stepsPerMm)) << 32) ^
                         (static_cast<uint64_t>(Steps(y, stepsPerMm)) & 0xffffffffu);
    auto [at, fresh] = last.try_emplace(key, static_cast<int64_t>(k), path);
    if (fresh) continue;
    if (path - at->second.second > still) out[k] = at->second.first;
    at->second = {static_cast<int64_t>(k), path};
  }
  return out;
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
        result_(result),
        sameEndBefore_(opt.journalPath.empty() ? std::vector<int64_t>()
                                               : SameEndBefore(job, opt.machine.stepsPerMm)) {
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

  void SetAlarm(int code, int fileLine) {
    alarm_ = code;
    alarmLine_ = fileLine;
  }
  void SetFlushed() { flushed_ = true; }

  void WriteNow(Durability durability = Durability::PowerLoss) {
    if (opt_.journalPath.empty()) return;
    lastJournal_ = SteadySeconds();
    if (durability == Durability::PowerLoss) lastSynced_ = lastJournal_;
    JournalRecord rec = journal_;
    rec.alarm = alarm_;
    rec.alarmLine = alarmLine_;
    rec.flushed = flushed_;
    rec.acked = result_.jobAcked;
    rec.done = std::min(result_.jobDone, result_.jobAcked);
    rec.sent = std::max({result_.jobSent, result_.jobAcked, reserved_});
    rec.written = std::min(written_, rec.sent);
    WriteJournal(opt_.journalPath, rec, durability);
  }

  // Write-ahead: before job lines past what the journal allows are sent, it
  // allows kAhead more, so after a crash of plot (SIGKILL) its `sent` still
  // bounds what may have run and its `done` is at most that many lines old.
  // Only one record in journalEveryS is fsync'd: on a fast link (a served
  // simulator) a sync every kAhead lines would cost more than the plot.
  // A crashed sender's device rests at the end of the last line of a write
  // that reached it; the resume takes the first line ending there from the
  // record's `written` - 1 on. So no write may end on a step that a line
  // from there on ends on too (a stroke's passes meeting): a new record moves
  // `written` up to the write, and a write that repeats a step within itself
  // ends before. Returns the stream line the lines may be written up to.
  int64_t BeforeSend(int64_t fromStream, int64_t streamCount) {
    static constexpr int64_t kAhead = 64;
    if (opt_.journalPath.empty()) return streamCount;
    const int64_t first = from_ + std::max<int64_t>(0, fromStream - pre_);
    int64_t upTo = from_ + std::max<int64_t>(0, streamCount - pre_);
    if (upTo <= first) return streamCount;            // the driver's own lines
    auto repeats = [&](int64_t end, int64_t since) {  // line end - 1 ends where one from since does
      return sameEndBefore_[static_cast<size_t>(end - 1)] >= std::max<int64_t>(0, since);
    };
    if (upTo <= reserved_ && !repeats(upTo, written_ - 1)) return streamCount;
    while (upTo > first + 1 && repeats(upTo, first - 1)) --upTo;  // line `first` cannot repeat
    written_ = first;
    reserved_ = std::max(reserved_, std::min(total_, upTo + kAhead));
    const bool sync = SteadySeconds() - lastSynced_ >= opt_.journalEveryS;
    WriteNow(sync ? Durability::PowerLoss : Durability::ProcessCrash);
    return pre_ + (upTo - from_);
  }

  // The stream ended with plot alive: its counts are exact, and lines written
  // into a link that died may never have arrived.
  void StreamEnded() { written_ = 0; }

  // After each reply: counts, the journal at most every journalEveryS, progress.
  void OnProgress(const StreamResult& s, int64_t streamLines) {
    Count(s, streamLines);
    if (!opt_.journalPath.empty() && SteadySeconds() - lastJournal_ >= opt_.journalEveryS)
      WriteNow();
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
  double lastJournal_ = 0, lastSynced_ = 0, startClock_ = 0;  // wall, wall, link clock
  int alarm_ = 0, alarmLine_ = 0;
  bool flushed_ = false;
  int64_t reserved_ = 0;  // job lines the journal allows to have been sent
  int64_t written_ = 0;   // job lines written before the last write-ahead (0: not known)
  const std::vector<int64_t> sameEndBefore_;
};

// The stream's pauses put to the user, the journal written first (a crash
// at the prompt resumes at the pause).
std::function<bool(const StreamLine&)> PauseHook(const GcodeJob& job, const PlotOptions& opt,
                                                 JobTracker& tracker) {
  return [&job, &opt, &tracker](const StreamLine& at) {
    tracker.WriteNow();
    PauseRequest q;
    q.fileLine = at.fileLine;
    if (at.jobIndex >= 0 && !job.parts.empty()) q.pen = PenAt(job, at.jobIndex);
    q.prompt = q.pen ? PenPrompt(q.pen->pen)
                     : "the job paused (M0 at line " + std::to_string(at.fileLine) +
                           "); press Enter to go on";
    if (opt.log) opt.log("pause at line " + std::to_string(at.fileLine) + ": " + q.prompt);
    return opt.onPause(q);
  };
}

// On --resume of a job with pens: the pen it goes on with, asked for first
// (after a crash the holder may hold any); false when the user aborts.
bool AskResumePen(const GcodeJob& job, const PlotOptions& opt, int64_t from, PlotResult& result) {
  if (!opt.resume || !opt.onPause || job.parts.empty()) return true;
  PauseRequest q;
  q.pen = PenAt(job, from);
  q.prompt = PenPrompt(q.pen->pen);
  if (opt.log)
    opt.log("resume with pen " + std::to_string(q.pen->index + 1) + " of " +
            std::to_string(q.pen->count) + ": " + q.prompt);
  if (opt.onPause(q)) return true;
  result.stream.stop = StopKind::Aborted;
  result.stream.message = "aborted by the user before resuming with pen '" + q.pen->pen.name + "'";
  return false;
}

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
  streamer.SetLog(opt.log);
  const GrblStatus status = ConnectAndUnlock(link, streamer, job, journal, opt);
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
  hooks.beforeSend = [&](int64_t first, int64_t end) { return tracker.BeforeSend(first, end); };
  hooks.interrupted = opt.interrupted;
  hooks.terminated = opt.terminated;
  hooks.askResume = opt.askResume;
  hooks.realtime = opt.realtime;
  if (opt.onPause) hooks.onPause = PauseHook(job, opt, tracker);
  if (!AskResumePen(job, opt, from, result)) return result;
  result.stream = streamer.Stream(lines, hooks);
  tracker.StreamEnded();
  tracker.Count(result.stream, streamLines);
  if (result.stream.failedLine >= 0)
    result.failedFileLine = lines[static_cast<size_t>(result.stream.failedLine)].fileLine;
  if (result.stream.stop == StopKind::Alarm) {
    result.positionLost = AlarmLosesPosition(result.stream.code) && !opt.machine.homing;
    result.fromFileLine = StoppedAtFileLine(streamer, job, opt, result);
    tracker.SetAlarm(result.stream.code, result.fromFileLine);
  }
  const StopKind stop = result.stream.stop;
  if (stop == StopKind::DeviceError || stop == StopKind::Aborted || stop == StopKind::Alarm ||
      stop == StopKind::DeviceReset)
    tracker.SetFlushed();  // the device was reset: what it had queued is gone
  tracker.WriteNow();
  if (result.stream.stop == StopKind::DeviceError || result.stream.stop == StopKind::Aborted)
    LiftAfterStop(streamer, opt);
  return result;
}

}  // namespace penrelief::drivers
