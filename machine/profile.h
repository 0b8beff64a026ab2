// A plotter's machine profile (machines/*.toml), read once into a validated
// struct shared by toolpath/, simulator/ and drivers/. Page geometry is in
// millimetres with the page origin at the top-left corner and y down (as in
// SVG); the profile says where the machine's origin lies and how its axes run.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/color.h"

namespace penrelief::machine {

enum class PenKind { Servo, ZAxis };
enum class Corner { BottomLeft, TopLeft, BottomRight, TopRight };
enum class PageFit { None, Fit };

// One pen of the profile. A profile with [pen] alone has one, named "pen";
// [[pens]] lists several that share [pen]'s holder (its kind, servo or Z
// settings and move time), each with its own width, colour, feed and dwells.
struct Pen {
  std::string name = "pen";  // letters, digits, '-' and '_'
  double widthMm = 0.3;
  Rgb color;                      // black unless [[pens]] color says
  double drawFeedMmMin = 3000.0;  // motion.draw_feed_mm_min unless the pen sets its own
  double upDwellMs = 150.0;       // pen.up_dwell_ms unless the pen sets its own
  double downDwellMs = 150.0;     // pen.down_dwell_ms unless the pen sets its own
};
constexpr size_t kMaxPens = 8;

struct MachineProfile {
  std::string name;
  std::string path;  // the file it came from, for messages

  // Drawable area: machine coordinates run from the origin corner into the
  // area, x along the page width and y along its height; a sign of -1 makes
  // that axis negative (GRBL machines homed to the far corner).
  double areaWidthMm = 210.0;
  double areaHeightMm = 297.0;
  Corner origin = Corner::BottomLeft;
  int xSign = 1;
  int ySign = 1;

  // Pen: the holder, and the first pen's width, feed and dwells (pens[0]'s;
  // ForPen gives another pen's).
  PenKind penKind = PenKind::Servo;
  double penWidthMm = 0.3;
  int servoDownS = 1000;  // M3 S<down> lowers the pen
  int servoUpS = 0;       // 0: M5 lifts it, else M3 S<up>
  double zUpMm = 5.0;     // Z pen: heights and the feed of the Z moves
  double zDownMm = 0.0;
  double zFeedMmMin = 1000.0;
  double penUpDwellMs = 150.0;    // G4 after lifting
  double penDownDwellMs = 150.0;  // G4 after lowering
  double penMoveMs = 100.0;       // the actuator's travel time (simulator)

  // Pens: one at least. namedPens: the profile lists [[pens]], so its jobs
  // name each pen and pause to change them ([pen_change]).
  std::vector<Pen> pens = {Pen{}};
  bool namedPens = false;
  double parkXMm = 0.0, parkYMm = 0.0;  // pen_change.park_mm: where pens are changed (machine mm)
  double penChangeSeconds = 30.0;       // pen_change.seconds: a change's time in the estimate

  // Motion (GRBL $-settings; x and y share them, z has its own).
  double drawFeedMmMin = 3000.0;
  double travelFeedMmMin = 9000.0;
  double accelMmS2 = 1000.0;
  double junctionDeviationMm = 0.01;
  double stepsPerMm = 80.0;
  double zStepsPerMm = 400.0;
  double zMaxRateMmMin = 1000.0;
  double zAccelMmS2 = 500.0;
  double zTravelMm = 10.0;
  bool homing = false;  // limit switches: $H is allowed and expected

  // Link.
  int baud = 115200;
  int rxBufferBytes = 128;
  int plannerBlocks = 15;  // moves the device's planner holds (GRBL 1.1: 16 slots, one kept free)

  // Page placement of a drawing on the area.
  double marginMm = 10.0;
  PageFit fit = PageFit::Fit;
  bool center = true;
  int rotationDeg = 0;  // 0, 90, 180, 270: the drawing turned clockwise on the area
};

// Loads and validates a profile; unknown keys and out-of-range values are
// usage Errors naming the file, line and key.
MachineProfile LoadMachine(const std::string& path);

// The profile as seen by one pen: penWidthMm, drawFeedMmMin and the dwells
// are that pen's (pens[pen]).
MachineProfile ForPen(const MachineProfile& m, size_t pen);

// The index of the pen named `name`, or -1.
int FindPen(const MachineProfile& m, std::string_view name);

// The pens' names for messages: "'fine', 'bold' and 'blue'".
std::string PenNames(const MachineProfile& m);

// The order pens draw in: the `stated` names first (a name the profile lacks
// is a usage Error; one not in `used` is passed over), then the rest of
// `used` light to dark (lighter colour first, then the finer pen, then the
// profile's order): a dark ink drawn first would be smeared through a light one.
std::vector<int> PenOrder(const MachineProfile& m, const std::vector<int>& used,
                          const std::vector<std::string>& stated);

// The profile the demo and tests use when none is named.
std::string
DefaultMachinePath();  // machines/grbl_servo_a4.toml in the data folder (core/data_dir.h)

// The pen rules the firmware applies to this profile: a servo pen is down at
// S above the middle of its up and down values; a Z pen at or below z_down_mm
// plus what printing to 3 decimals and rounding to whole steps may add.
double ServoThresholdS(const MachineProfile& m);
double ZPenDownThresholdMm(const MachineProfile& m);

// Machine x, y (mm) of a point given in area coordinates (mm from the area's
// top-left corner, y down), and back.
void AreaToMachine(const MachineProfile& m, double ax, double ay, double& mx, double& my);
void MachineToArea(const MachineProfile& m, double mx, double my, double& ax, double& ay);

}  // namespace penrelief::machine
