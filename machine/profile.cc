#include "machine/profile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>

#include "core/config.h"
#include "core/data_dir.h"
#include "core/error.h"
#include "core/format.h"
#include "firmware_host/motion.h"

namespace penrelief::machine {

namespace {

Corner ParseCorner(const std::string& s) {
  if (s == "top-left") return Corner::TopLeft;
  if (s == "bottom-right") return Corner::BottomRight;
  if (s == "top-right") return Corner::TopRight;
  return Corner::BottomLeft;
}

bool ValidPenName(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) return false;
  return true;
}

// [[pens]]: each pen's name, width, colour, and feed and dwells over the
// profile's own (already read into m).
void ParsePens(ConfigFile& cfg, MachineProfile& m) {
  const size_t count = cfg.TableCount("pens");
  if (count == 0) return;
  if (count > kMaxPens)
    cfg.Fail("pens", "lists " + std::to_string(count) + " pens; a profile holds at most " +
                         std::to_string(kMaxPens));
  m.namedPens = true;
  m.pens.clear();
  for (size_t i = 0; i < count; ++i) {
    const std::string k = "pens[" + std::to_string(i) + "].";
    Pen p;
    p.name = cfg.RequiredString(k + "name");
    if (!ValidPenName(p.name))
      cfg.Fail(k + "name", "= \"" + p.name +
                               "\" must be 1 to 32 letters, digits, '-' or '_' (it names the pen "
                               "in G-code comments and SVG layers)");
    for (size_t j = 0; j < i; ++j)
      if (m.pens[j].name == p.name)
        cfg.Fail(k + "name", "= \"" + p.name + "\" is the name of pens[" + std::to_string(j) +
                                 "] already; each pen needs its own name");
    p.widthMm = cfg.RequiredNumber(k + "width_mm", Range::Closed(0.01, 10.0));
    const std::string color = cfg.String(k + "color", "black");
    std::optional<Rgb> rgb = ParseCssColor(color);
    if (!rgb)
      cfg.Fail(k + "color", "= \"" + color +
                                "\" is not a CSS colour (a name such as \"navy\", #rgb, #rrggbb "
                                "or rgb(r, g, b))");
    p.color = *rgb;
    p.drawFeedMmMin =
        cfg.Number(k + "draw_feed_mm_min", m.drawFeedMmMin, Range::Closed(1.0, 200000.0));
    if (p.drawFeedMmMin > m.travelFeedMmMin)
      cfg.Fail(k + "draw_feed_mm_min",
               "exceeds motion.travel_feed_mm_min (the machine's maximum rate)");
    p.upDwellMs = cfg.Number(k + "up_dwell_ms", m.penUpDwellMs, Range::Closed(0.0, 10000.0));
    p.downDwellMs = cfg.Number(k + "down_dwell_ms", m.penDownDwellMs, Range::Closed(0.0, 10000.0));
    m.pens.push_back(p);
  }
}

// [pen_change]: where and how long pens are changed.
void ParsePenChange(ConfigFile& cfg, MachineProfile& m) {
  m.penChangeSeconds = cfg.Number("pen_change.seconds", m.penChangeSeconds, Range::Closed(0, 3600));
  if (auto park = cfg.NumberArray("pen_change.park_mm", 2)) {
    double ax, ay;
    MachineToArea(m, (*park)[0], (*park)[1], ax, ay);
    constexpr double kSlack = 5e-4;
    if (!(ax >= -kSlack && ay >= -kSlack && ax <= m.areaWidthMm + kSlack &&
          ay <= m.areaHeightMm + kSlack))
      cfg.Fail("pen_change.park_mm", "= [" + FormatNumber((*park)[0]) + ", " +
                                         FormatNumber((*park)[1]) +
                                         "] lies outside the drawable area (machine mm)");
    m.parkXMm = (*park)[0];
    m.parkYMm = (*park)[1];
  }
}

}  // namespace

MachineProfile LoadMachine(const std::string& path) {
  ConfigFile cfg = ConfigFile::Load(path);
  MachineProfile m;
  m.path = path;
  m.name = cfg.String("name", path);

  m.areaWidthMm = cfg.RequiredNumber("area.width_mm", Range::Closed(1.0, 5000.0));
  m.areaHeightMm = cfg.RequiredNumber("area.height_mm", Range::Closed(1.0, 5000.0));
  m.origin = ParseCorner(cfg.Choice("area.origin", "bottom-left",
                                    {"bottom-left", "top-left", "bottom-right", "top-right"}));
  m.xSign = cfg.Choice("area.x_axis", "positive", {"positive", "negative"}) == "negative" ? -1 : 1;
  m.ySign = cfg.Choice("area.y_axis", "positive", {"positive", "negative"}) == "negative" ? -1 : 1;

  m.penKind =
      cfg.Choice("pen.kind", "servo", {"servo", "z"}) == "z" ? PenKind::ZAxis : PenKind::Servo;
  const bool listed = cfg.TableCount("pens") > 0;
  // A profile that lists [[pens]] over a one-pen profile it extends replaces its width.
  if (listed && cfg.Layer("pen.width_mm") > cfg.Layer("pens")) cfg.Drop("pen.width_mm");
  if (listed && cfg.Has("pen.width_mm"))
    cfg.Fail("pen.width_mm", "conflicts with [[pens]], whose entries give each pen's width");
  if (!listed) m.penWidthMm = cfg.RequiredNumber("pen.width_mm", Range::Closed(0.01, 10.0));
  if (m.penKind == PenKind::Servo) {
    m.servoDownS = static_cast<int>(cfg.Integer("pen.down_s", 1000, Range::Closed(0, 100000)));
    m.servoUpS = static_cast<int>(cfg.Integer("pen.up_s", 0, Range::Closed(0, 100000)));
    if (m.servoDownS <= m.servoUpS)
      cfg.Fail("pen.down_s", "must be above pen.up_s (a higher S lowers the pen)");
  } else {
    m.zUpMm = cfg.Number("pen.z_up_mm", 5.0, Range::Closed(-100.0, 100.0));
    m.zDownMm = cfg.Number("pen.z_down_mm", 0.0, Range::Closed(-100.0, 100.0));
    m.zFeedMmMin = cfg.Number("pen.z_feed_mm_min", 1000.0, Range::Closed(1.0, 100000.0));
    if (m.zUpMm <= m.zDownMm) cfg.Fail("pen.z_up_mm", "must be above pen.z_down_mm");
    if (m.zUpMm > 0 && m.zDownMm < 0)
      cfg.Fail("pen.z_down_mm",
               "is below 0 while pen.z_up_mm is above: the Z axis works on one side of 0");
  }
  m.penUpDwellMs = cfg.Number("pen.up_dwell_ms", 150.0, Range::Closed(0.0, 10000.0));
  m.penDownDwellMs = cfg.Number("pen.down_dwell_ms", 150.0, Range::Closed(0.0, 10000.0));
  m.penMoveMs = cfg.Number("pen.move_ms", 100.0, Range::Closed(0.0, 10000.0));

  m.drawFeedMmMin = cfg.Number("motion.draw_feed_mm_min", 3000.0, Range::Closed(1.0, 200000.0));
  m.travelFeedMmMin = cfg.Number("motion.travel_feed_mm_min", 9000.0, Range::Closed(1.0, 200000.0));
  m.accelMmS2 = cfg.Number("motion.accel_mm_s2", 1000.0, Range::Closed(1.0, 100000.0));
  m.junctionDeviationMm =
      cfg.Number("motion.junction_deviation_mm", 0.01, Range::Closed(0.0, 10.0));
  m.stepsPerMm = cfg.Number("motion.steps_per_mm", 80.0, Range::Closed(1.0, 100000.0));
  m.zStepsPerMm = cfg.Number("motion.z_steps_per_mm", 400.0, Range::Closed(1.0, 100000.0));
  m.zMaxRateMmMin = cfg.Number("motion.z_max_rate_mm_min", 1000.0, Range::Closed(1.0, 200000.0));
  m.zAccelMmS2 = cfg.Number("motion.z_accel_mm_s2", 500.0, Range::Closed(1.0, 100000.0));
  m.zTravelMm = cfg.Number("motion.z_travel_mm", 10.0, Range::Closed(0.0, 1000.0));
  m.homing = cfg.Bool("motion.homing", false);
  if (m.drawFeedMmMin > m.travelFeedMmMin)
    cfg.Fail("motion.draw_feed_mm_min",
             "exceeds motion.travel_feed_mm_min (the machine's maximum rate)");
  if (m.penKind == PenKind::ZAxis &&
      (std::fabs(m.zUpMm) > m.zTravelMm || std::fabs(m.zDownMm) > m.zTravelMm))
    cfg.Fail("pen.z_up_mm", "is beyond motion.z_travel_mm");

  m.baud = static_cast<int>(cfg.Integer("link.baud", 115200, Range::Closed(300, 4000000)));
  m.rxBufferBytes =
      static_cast<int>(cfg.Integer("link.rx_buffer_bytes", 128, Range::Closed(16, 1024)));
  m.plannerBlocks = static_cast<int>(
      cfg.Integer("link.planner_blocks", 15, Range::Closed(1, fw::Motion::kMaxBlocks - 1)));

  m.marginMm = cfg.Number("page.margin_mm", 10.0, Range::AtLeast(0.0));
  if (2 * m.marginMm >= std::min(m.areaWidthMm, m.areaHeightMm))
    cfg.Fail("page.margin_mm", "leaves no drawable area");
  m.fit = cfg.Choice("page.fit", "fit", {"fit", "none"}) == "none" ? PageFit::None : PageFit::Fit;
  m.center = cfg.Bool("page.center", true);
  long long rot = cfg.Integer("page.rotation_deg", 0, Range::Closed(0, 270));
  if (rot % 90 != 0) cfg.Fail("page.rotation_deg", "must be 0, 90, 180 or 270");
  m.rotationDeg = static_cast<int>(rot);

  m.pens[0].widthMm = m.penWidthMm;
  m.pens[0].drawFeedMmMin = m.drawFeedMmMin;
  m.pens[0].upDwellMs = m.penUpDwellMs;
  m.pens[0].downDwellMs = m.penDownDwellMs;
  ParsePens(cfg, m);
  m = ForPen(m, 0);
  ParsePenChange(cfg, m);
  cfg.RejectUnknownKeys();
  return m;
}

MachineProfile ForPen(const MachineProfile& m, size_t pen) {
  MachineProfile out = m;
  const Pen& p = m.pens.at(pen);
  out.penWidthMm = p.widthMm;
  out.drawFeedMmMin = p.drawFeedMmMin;
  out.penUpDwellMs = p.upDwellMs;
  out.penDownDwellMs = p.downDwellMs;
  return out;
}

int FindPen(const MachineProfile& m, std::string_view name) {
  for (size_t i = 0; i < m.pens.size(); ++i)
    if (m.pens[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string PenNames(const MachineProfile& m) {
  std::string out;
  for (size_t i = 0; i < m.pens.size(); ++i) {
    if (i > 0) out += i + 1 == m.pens.size() ? " and " : ", ";
    out += "'" + m.pens[i].name + "'";
  }
  return out;
}

std::vector<int> PenOrder(const MachineProfile& m, const std::vector<int>& used,
                          const std::vector<std::string>& stated) {
  std::vector<int> order;
  for (const std::string& name : stated) {
    const int p = FindPen(m, name);
    if (p < 0)
      ThrowUsage("the pen order names '" + name + "', which " + m.path + " does not have (it has " +
                 PenNames(m) + ")");
    if (std::find(used.begin(), used.end(), p) != used.end() &&
        std::find(order.begin(), order.end(), p) == order.end())
      order.push_back(p);
  }
  std::vector<int> rest;
  for (int p : used)
    if (std::find(order.begin(), order.end(), p) == order.end()) rest.push_back(p);
  // Light to dark: a dark ink drawn first would be smeared through the light one.
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
    const Pen& pa = m.pens[static_cast<size_t>(a)];
    const Pen& pb = m.pens[static_cast<size_t>(b)];
    const double la = Luminance(pa.color), lb = Luminance(pb.color);
    if (la != lb) return la > lb;
    if (pa.widthMm != pb.widthMm) return pa.widthMm < pb.widthMm;
    return a < b;
  });
  order.insert(order.end(), rest.begin(), rest.end());
  return order;
}

std::string DefaultMachinePath() {
  return DataPath("machines/grbl_servo_a4.toml");
}

double ServoThresholdS(const MachineProfile& m) {
  return 0.5 * (m.servoUpS + m.servoDownS);
}

double ZPenDownThresholdMm(const MachineProfile& m) {
  return m.zDownMm + 0.5 / m.zStepsPerMm + 5e-4;
}

void AreaToMachine(const MachineProfile& m, double ax, double ay, double& mx, double& my) {
  bool right = m.origin == Corner::BottomRight || m.origin == Corner::TopRight;
  bool bottom = m.origin == Corner::BottomLeft || m.origin == Corner::BottomRight;
  double dx = right ? m.areaWidthMm - ax : ax;
  double dy = bottom ? m.areaHeightMm - ay : ay;
  mx = m.xSign * dx;
  my = m.ySign * dy;
}

void MachineToArea(const MachineProfile& m, double mx, double my, double& ax, double& ay) {
  bool right = m.origin == Corner::BottomRight || m.origin == Corner::TopRight;
  bool bottom = m.origin == Corner::BottomLeft || m.origin == Corner::BottomRight;
  double dx = m.xSign * mx;
  double dy = m.ySign * my;
  ax = right ? m.areaWidthMm - dx : dx;
  ay = bottom ? m.areaHeightMm - dy : dy;
}

}  // namespace penrelief::machine
