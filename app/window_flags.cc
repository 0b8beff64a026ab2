#include "app/window_flags.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "core/atomic_file.h"
#include "core/error.h"
#include "drivers/plot.h"
#include "drivers/preflight.h"
#include "drivers/transport.h"
#include "simulator/machine_config.h"
#include "simulator/simulator.h"

namespace penrelief::app {
namespace {

// The terminal's answer, read without blocking: 1 yes, 0 no, -1 none yet.
class TerminalAnswer {
 public:
  explicit TerminalAnswer(const std::string& question) {
    fd_ = open("/dev/tty", O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) return;
    const std::string q = "\n" + question + " [y/N] ";
    if (write(fd_, q.data(), q.size()) < 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  ~TerminalAnswer() {
    if (fd_ >= 0) close(fd_);
  }
  int Poll() {
    if (fd_ < 0) return -1;
    char c;
    while (read(fd_, &c, 1) == 1) {
      if (c == '\n' || c == '\r') return line_ == "y" || line_ == "Y" || line_ == "yes" ? 1 : 0;
      line_ += c;
    }
    return -1;
  }

 private:
  int fd_ = -1;
  std::string line_;
};

}  // namespace

bool AskAtPause(const drivers::PauseRequest& q) {
  std::fprintf(stderr, "\npenrelief: plot: %s ", q.prompt.c_str());
  std::fflush(stderr);
  char buf[256];
  const bool go = std::fgets(buf, sizeof buf, stdin) != nullptr;
  if (!go)
    std::fprintf(stderr, "(no answer: stdin is closed)\n");
  else if (!isatty(STDIN_FILENO))
    std::fputc('\n', stderr);  // a terminal echoed the answer's newline; a pipe does not
  return go;
}

void HookPauses(drivers::PlotOptions& opt, const drivers::GcodeJob& job, viewer::PlotWindow* window,
                sim::Simulator* device, std::function<void()> beforeAsk) {
  const machine::MachineProfile& m = opt.machine;
  auto penIndex = [&m](const machine::JobPen* p) {
    return p ? machine::FindPen(m, p->pen.name) : -1;
  };
  if (device) device->InsertPen(penIndex(drivers::PenAt(job, 0)));
  opt.onPause = [=](const drivers::PauseRequest& q) {
    if (beforeAsk) beforeAsk();
    const bool go = window ? window->AskFromPlot(q.prompt) : AskAtPause(q);
    if (go && device) device->InsertPen(penIndex(q.pen));
    return go;
  };
}

WindowFlags ReadWindowFlags(const ParsedArgs& a, const std::string& command) {
  WindowFlags f;
  f.window = a.Flag("--window");
  f.preview = a.Flag("--preview");
  f.exitWhenDone = a.Flag("--exit-when-done");
  f.screenshot = a.Value("--screenshot");
  if (!f.window && !f.preview && (f.exitWhenDone || f.screenshot))
    ThrowUsage(command + ": --screenshot and --exit-when-done go with --window");
  if (f.screenshot) CheckOutputPath(*f.screenshot, "the window's screenshot");
  return f;
}

std::unique_ptr<viewer::PlotWindow> OpenWindowIfAsked(const WindowFlags& f,
                                                      const machine::MachineProfile& machine,
                                                      const drivers::GcodeJob& job,
                                                      double timeFactor) {
  if (!f.window && !f.preview) return nullptr;
  drivers::CheckJobExtent(job, machine, "; the window draws only that area");
  viewer::PlotWindowOptions o;
  o.title = "penrelief: " + job.path + " on " + machine.name;
  o.exitWhenDone = f.exitWhenDone;
  o.screenshot = f.screenshot;
  o.timeFactor = timeFactor;
  return std::make_unique<viewer::PlotWindow>(machine, o);
}

bool PreviewAndAsk(viewer::PlotWindow& window, const machine::MachineProfile& machine,
                   const drivers::GcodeJob& job, const std::string& device) {
  const sim::SimConfig config = sim::ConfigFromMachine(machine);
  sim::Simulator preview(config);
  std::unique_ptr<drivers::Transport> raw = drivers::OpenSimulator(preview);
  std::unique_ptr<drivers::Transport> link = window.WatchSimulator(preview, *raw);
  drivers::PlotOptions opt;
  opt.machine = machine;
  opt.device = "preview simulator";
  opt.stream.rxBufferBytes = machine.rxBufferBytes;
  window.Hook(opt);
  // The preview changes pens itself, without asking.
  auto penIndex = [&](const machine::JobPen* p) {
    return p ? machine::FindPen(machine, p->pen.name) : -1;
  };
  preview.InsertPen(penIndex(drivers::PenAt(job, 0)));
  opt.onPause = [&](const drivers::PauseRequest& q) {
    preview.InsertPen(penIndex(q.pen));
    return true;
  };
  drivers::PlotResult r = window.Run([&] { return drivers::PlotJob(*link, job, opt); }, true);
  if (window.Aborted() || r.stream.stop != drivers::StopKind::Finished) {
    if (r.stream.stop != drivers::StopKind::Finished && !window.Aborted())
      std::fprintf(stderr, "penrelief: plot: the preview stopped: %s\n", r.stream.message.c_str());
    return false;
  }
  const std::string question = "preview done: send " + job.path + " to " + device + "?";
  TerminalAnswer terminal(question);
  return window.Ask(question, [&] { return terminal.Poll(); });
}

}  // namespace penrelief::app
