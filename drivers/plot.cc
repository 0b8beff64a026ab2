#include "drivers/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
                   before.y, j.after.x, j.after.y});
  }
  return out;
}

std::string PenPrompt(const machine::Pen& pen) {
  return "insert pen '" + pen.name + "' (" + FormatNumber(pen.widthMm) + " mm, " +
         HexColor(pen.color) + "), then press Enter";
}

ResumePlan PlanResume(const GcodeJob& job, const machine::MachineProfile& profile, int64_t done,
                      int64_t sent, const GrblStatus* status) {
  // The pen of the part the resume starts in: its dwells lift and lower it.
  const machine::JobPen* jobPen = PenAt(job, done);
  const int penIndex = jobPen ? machine::FindPen(profile, jobPen->pen.name) : -1;
  const machine::MachineProfile m =
      penIndex >= 0 ? machine::ForPen(profile, static_cast<size_t>(penIndex)) : profile;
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

PlotResult PlotJob(Transport& link, const GcodeJob& job, const PlotOptions& opt) {
  auto log = [&](const std::string& s) {
    if (opt.log) opt.log(s);
  };
  PlotResult result;
  const int64_t total = static_cast<int64_t>(job.lines.size());

  JournalRecord journal{job.hash, total, 0, 0};
  if (opt.resume) {
    std::optional<JournalRecord> rec =
        opt.journalPath.empty() ? std::nullopt : ReadJournal(opt.journalPath);
    if (!rec)
      ThrowUsage(job.path + ": --resume: no journal " + opt.journalPath + " (nothing to resume)");
    if (rec->jobHash != job.hash || rec->jobLines != total)
      ThrowData(job.path + ": the job changed since its journal was written; cannot resume");
    if (rec->done >= total)
      ThrowData(job.path + ": --resume: the journal says the job was plotted to the end");
    journal = *rec;
  }

  GrblStreamer streamer(link, opt.stream);
  StreamHooks hooks;
  hooks.log = opt.log;
  GrblStatus status = streamer.Connect(opt.device);
  log("link: " + link.Description());
  auto command = [&](const std::string& line) {
    GrblReply r = streamer.Command(line);
    if (r.kind != ReplyKind::Ok)
      ThrowData(opt.device + ": '" + line + "' was refused: " + r.text +
                (r.kind == ReplyKind::Error ? " (" + GrblErrorMeaning(r.code) + ")" : ""));
  };
  if (status.state.rfind("Alarm", 0) == 0) {
    // Unlock, read where the machine stopped, lift the pen, and only then
    // home: a homing cycle must not drag a lowered pen across the paper, and
    // the position before homing is what locates the stop for --resume.
    log("device in alarm: $X");
    command("$X");
    status = streamer.QueryStatus();
    if (opt.machine.homing) {
      for (const std::string& l : PenUpLines(opt.machine)) command(l);
      const double until = link.Now() + opt.stream.stopTimeoutS;
      while (streamer.QueryStatus().state != "Idle")  // $H is refused while moving
        if (link.Now() > until) ThrowData(opt.device + ": the pen did not lift (never idle)");
      log("homing: $H");
      command("$H");
    }
  }
  result.rxBufferBytes = streamer.rxBufferBytes();
  log("receive buffer " + std::to_string(streamer.rxBufferBytes()) + " bytes, " +
      (opt.stream.sendAndWait ? "send-and-wait" : "character counting"));

  std::vector<StreamLine> lines;
  int64_t from = 0;
  if (opt.resume && !opt.machine.homing && status.hasPosition) {
    // A board that reboots when the port opens (DTR) starts at the origin
    // wherever the pen is. Without homing its position is lost; resuming
    // would draw the rest offset.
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
  if (opt.resume) {
    result.resume =
        PlanResume(job, opt.machine, journal.done, std::max(journal.sent, journal.acked), &status);
    from = result.resume.from;
    lines = result.resume.preamble;
    const std::string at =
        from < static_cast<int64_t>(job.lines.size())
            ? "line " + std::to_string(job.lines[static_cast<size_t>(from)].fileLine)
            : std::string("the end of the job");
    log("resume at " + at + Fmt(" from (%.3f, %.3f)", result.resume.x, result.resume.y) +
        (result.resume.midLine ? ", mid-line" : "") +
        (result.resume.positionMatched ? "" : " (device position not on the job's path)"));
  }
  const int64_t pre = static_cast<int64_t>(lines.size());
  std::vector<StreamLine> rest = StreamLines(job, from);
  lines.insert(lines.end(), rest.begin(), rest.end());

  std::vector<double> cumEst(static_cast<size_t>(total) + 1, 0.0), cumPen(cumEst);
  for (int64_t i = 0; i < total; ++i) {
    cumEst[static_cast<size_t>(i) + 1] =
        cumEst[static_cast<size_t>(i)] + job.lines[static_cast<size_t>(i)].seconds;
    cumPen[static_cast<size_t>(i) + 1] =
        cumPen[static_cast<size_t>(i)] + job.lines[static_cast<size_t>(i)].penDownMm;
  }
  const int64_t ackedFloor = journal.acked, sentFloor = journal.sent;
  auto jobCounts = [&](const StreamResult& s) {
    result.jobAcked = std::max(ackedFloor, from + std::max<int64_t>(0, s.acked - pre));
    result.jobSent =
        std::max({sentFloor, result.jobAcked, from + std::max<int64_t>(0, s.sent - pre)});
    result.jobDone = from + std::max<int64_t>(0, s.done - pre);
    if (s.stop == StopKind::Finished && s.done == static_cast<int64_t>(lines.size()))
      result.jobAcked = result.jobDone = result.jobSent = total;
  };
  auto writeJournal = [&]() {
    if (opt.journalPath.empty()) return;
    journal.acked = result.jobAcked;
    journal.done = std::min(result.jobDone, result.jobAcked);
    journal.sent = std::max(result.jobSent, result.jobAcked);
    WriteJournal(opt.journalPath, journal);
  };
  if (!opt.journalPath.empty()) {
    result.jobAcked = std::max(ackedFloor, from);
    result.jobSent = std::max(sentFloor, result.jobAcked);
    result.jobDone = from;
    writeJournal();
  }
  double lastJournal = SteadySeconds();
  double startClock = link.Now();
  hooks.onProgress = [&](const StreamResult& s) {
    jobCounts(s);
    if (!opt.journalPath.empty() && SteadySeconds() - lastJournal >= opt.journalEveryS) {
      writeJournal();
      lastJournal = SteadySeconds();
    }
    if (!opt.onProgress) return;
    int64_t ackedJob = from + std::max<int64_t>(0, s.acked - pre);
    PlotProgress p;
    p.linesAcked = ackedJob;
    p.linesTotal = total;
    double est = cumEst.back();
    p.fraction = est > 0 ? cumEst[static_cast<size_t>(ackedJob)] / est : 1.0;
    p.penDownMm = cumPen[static_cast<size_t>(ackedJob)];
    p.penDownTotalMm = cumPen.back();
    p.elapsedS = link.Now() - startClock;
    double estDone = cumEst[static_cast<size_t>(ackedJob)] - cumEst[static_cast<size_t>(from)];
    double speed = estDone > 5.0 && p.elapsedS > 0 ? p.elapsedS / estDone : 1.0;
    p.etaS = (est - cumEst[static_cast<size_t>(ackedJob)]) * speed;
    p.linesPerS = p.elapsedS > 0 ? static_cast<double>(ackedJob - from) / p.elapsedS : 0.0;
    p.linesDone = std::min(result.jobDone, total);
    p.hasStatus = s.hasStatus;
    p.status = s.lastStatus;
    opt.onProgress(p);
  };
  hooks.interrupted = opt.interrupted;
  hooks.terminated = opt.terminated;
  hooks.askResume = opt.askResume;
  hooks.realtime = opt.realtime;
  if (opt.onPause)
    hooks.onPause = [&](const StreamLine& at) {
      writeJournal();  // a crash at the prompt resumes at the pause
      PauseRequest q;
      q.fileLine = at.fileLine;
      if (at.jobIndex >= 0 && !job.parts.empty()) q.pen = PenAt(job, at.jobIndex);
      q.prompt = q.pen ? PenPrompt(q.pen->pen)
                       : "the job paused (M0 at line " + std::to_string(at.fileLine) +
                             "); press Enter to go on";
      log("pause at line " + std::to_string(at.fileLine) + ": " + q.prompt);
      return opt.onPause(q);
    };
  if (opt.resume && opt.onPause && !job.parts.empty()) {
    PauseRequest q;
    q.pen = PenAt(job, from);
    q.prompt = PenPrompt(q.pen->pen);
    log("resume with pen " + std::to_string(q.pen->index + 1) + " of " +
        std::to_string(q.pen->count) + ": " + q.prompt);
    if (!opt.onPause(q)) {
      result.stream.stop = StopKind::Aborted;
      result.stream.message =
          "aborted by the user before resuming with pen '" + q.pen->pen.name + "'";
      return result;
    }
  }

  result.stream = streamer.Stream(lines, hooks);
  jobCounts(result.stream);
  if (result.stream.failedLine >= 0)
    result.failedFileLine = lines[static_cast<size_t>(result.stream.failedLine)].fileLine;
  writeJournal();
  if (result.stream.stop == StopKind::DeviceError || result.stream.stop == StopKind::Aborted) {
    try {
      if (streamer.QueryStatus().state.rfind("Alarm", 0) == 0) streamer.Command("$X");
      for (const std::string& l : PenUpLines(opt.machine)) streamer.Command(l);
    } catch (const Error& e) {
      log(std::string("pen up after the stop failed: ") + e.what());
    }
  }
  return result;
}

}  // namespace penrelief::drivers
