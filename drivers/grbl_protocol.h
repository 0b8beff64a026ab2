// GRBL 1.1 replies as the device sends them, one line each.
#pragma once

#include <string>
#include <string_view>

namespace penrelief::drivers {

struct GrblStatus {
  std::string state;  // Idle, Run, Hold:0, Alarm, ...
  bool hasPosition = false;
  double mpos[3] = {0, 0, 0};  // machine position (WPos + WCO when the device reports WPos)
  bool hasWco = false;
  double wco[3] = {0, 0, 0};
  int blocksFree = -1, bytesFree = -1;  // Bf: planner blocks and receive bytes free
  // Connect only: a running device's parser state ($G: "G1 G54 ... M3 ..."),
  // read before the reset that clears it; empty: none (a fresh board).
  std::string modal;
};

enum class ReplyKind { Ok, Error, Alarm, Status, Banner, Message, Other };

struct GrblReply {
  ReplyKind kind = ReplyKind::Other;
  int code = 0;       // error:N, ALARM:N
  std::string text;   // the line as received
  GrblStatus status;  // for Status
};

// Classifies one line (without its line ending).
GrblReply ParseReply(std::string_view line);

}  // namespace penrelief::drivers
