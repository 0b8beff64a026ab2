// Streams G-code lines to a GRBL 1.1 device over any Transport: banner and
// soft reset, character-counting flow control (or send-and-wait), status
// polling, and stops on error:N, ALARM:N, silence, link loss and Ctrl-C.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivers/grbl_protocol.h"
#include "drivers/transport.h"

namespace penrelief::drivers {

struct StreamOptions {
  int rxBufferBytes = 128;  // the device's receive buffer; Bf: at idle overrides it
  bool useReportedBuffer = true;
  bool sendAndWait = false;     // one line at a time, each waiting for its ok
  double bannerTimeoutS = 2.5;  // per attempt; a soft reset is the second attempt
  double replyTimeoutS = 5.0;   // silence while replies are due stops the job
  double pollIntervalS = 0.2;   // '?' about 5 Hz, on the transport's clock
  // Where the link knows its device is quiet (Transport::QuietFor), a quiet
  // span longer than this is waited out in one step, polled at its end: a
  // long move costs a few polls, not 5 a virtual second.
  double skipQuietOverS = 1.0;
  double stopTimeoutS = 30.0;      // draining the planner after an error
  double commandTimeoutS = 120.0;  // one command ($H homing) while status replies come
  double positionTolMm = 0.05;     // a reported position lies on a move within this
};

struct StreamLine {
  std::string text;
  int64_t jobIndex = -1;  // index into the job, -1 for lines the driver adds
  int fileLine = 0;
  bool makesBlock = false;
  bool pause = false;                     // M0: the device holds there until cycle start
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // the move's ends (mm), where makesBlock
  double seconds = 0;                     // the estimate's time for the line (a dwell's length)
};

enum class StopKind { Finished, DeviceError, Alarm, Silent, LinkLost, DeviceReset, Aborted };

struct StreamResult {
  StopKind stop = StopKind::Finished;
  std::string message;      // one line for the user; empty when finished
  int64_t sent = 0;         // stream lines written (the device may have run them unanswered)
  int64_t acked = 0;        // stream lines acknowledged with ok
  int64_t done = 0;         // stream lines known to have finished moving
  int64_t failedLine = -1;  // the stream line error:N answered
  int code = 0;             // N of error:N or ALARM:N
  bool hasStatus = false;
  GrblStatus lastStatus;
  int64_t maxBytesInFlight = 0;
  int plannerBlocks = -1;  // the device's planner: the most Bf blocks free seen; -1 unknown
  double startTime = 0, endTime = 0;  // transport clock
};

struct StreamHooks {
  std::function<void(const StreamResult&)> onProgress;  // after each reply that moved on
  std::function<bool()> interrupted;                    // polled; true once Ctrl-C was pressed
  std::function<bool()> terminated;  // polled; true once asked to end (SIGTERM): as Ctrl-C, unasked
  std::function<bool()> askResume;   // held, pen up: true resumes, false aborts
  std::function<char()> realtime;    // polled; a real-time byte to send now ('!', '~'), 0: none
  // The device holds at a pause line (M0), everything before it done: true
  // sends cycle start ('~'), false aborts. Without it the device stays held.
  std::function<bool(const StreamLine&)> onPause;
  std::function<void(const std::string&)> log;
  // Called before stream lines [from, count) are written (a write-ahead
  // journal): up to which line they may be written now (more than `from`).
  std::function<int64_t(int64_t from, int64_t count)> beforeSend;
};

class GrblStreamer {
 public:
  GrblStreamer(Transport& link, StreamOptions options);

  // Finds the device with '?': one already running finishes what it has and
  // is soft-reset from rest; one that reset on opening sends its banner; a
  // silent one is soft-reset. Then reads the status (and the buffer sizes
  // where Bf: is reported). Throws a data Error naming `device` when no
  // banner comes.
  GrblStatus Connect(const std::string& device);
  // Sends '?' and returns the next status report; throws when none comes.
  GrblStatus QueryStatus();
  // Sends one line and returns its ok, error or alarm reply; throws on silence.
  GrblReply Command(const std::string& line);
  // Streams `lines` until all are acknowledged and the machine is idle, or a stop.
  StreamResult Stream(const std::vector<StreamLine>& lines, const StreamHooks& hooks);

  int rxBufferBytes() const { return rx_; }
  // What the streamer says under --verbose, from now on (Stream takes the hooks' log).
  void SetLog(std::function<void(const std::string&)> log) { log_ = std::move(log); }

 private:
  class Run;  // one Stream call
  bool ReadLine(std::string& line, double deadline);
  bool LineWaiting() const { return pending_.find('\n') != std::string::npos; }
  // Soft reset (0x18), then reads until GRBL's banner (true) or the banner timeout.
  bool ResetAndAwaitBanner();
  GrblStatus AfterBanner();
  void WaitWhileBusy(const std::string& device, GrblStatus status);
  std::string ParserState();
  void Calibrate(const GrblStatus& st);
  void Log(const std::string& s) const;
  // True once the link's clock reached t (within rounding of virtual time).
  bool Due(double t) const;

  Transport& link_;
  StreamOptions opt_;
  std::string pending_;
  double lastRx_ = 0;
  int rx_;
  int plannerCap_ = -1;
  std::function<void(const std::string&)> log_;
};

}  // namespace penrelief::drivers
