#include "simulator/outputs.h"

#include <array>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/json.h"

namespace penrelief::sim {

Image CanvasImage(const Simulator& sim) {
  const std::vector<uint8_t>& mask = sim.PenMask();
  if (mask.empty()) {
    Image image(sim.CanvasWidthPx(), sim.CanvasHeightPx(), 1);
    image.pixels = sim.Canvas();
    return image;
  }
  // Inks filter the paper's light: where pens overlap their colours multiply.
  const std::vector<SimPen>& pens = sim.Config().pens;
  std::vector<std::array<uint8_t, 3>> colour(256);
  for (int bits = 0; bits < 256; ++bits) {
    double c[3] = {1, 1, 1};
    for (size_t k = 0; k < pens.size(); ++k)
      if (bits & (1 << k))
        for (int i = 0; i < 3; ++i) c[i] *= pens[k].rgb[i] / 255.0;
    for (int i = 0; i < 3; ++i)
      colour[static_cast<size_t>(bits)][static_cast<size_t>(i)] =
          static_cast<uint8_t>(std::lround(255 * c[i]));
  }
  Image image(sim.CanvasWidthPx(), sim.CanvasHeightPx(), 3);
  for (size_t p = 0; p < mask.size(); ++p)
    for (int i = 0; i < 3; ++i)
      image.pixels[3 * p + static_cast<size_t>(i)] = colour[mask[p]][static_cast<size_t>(i)];
  return image;
}

std::string TraceSvg(const Simulator& sim, const SimConfig& c) {
  char buf[160];
  std::string svg;
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%gmm\" height=\"%gmm\" "
                "viewBox=\"0 0 %g %g\">\n",
                c.canvasWidthMm, c.canvasHeightMm, c.canvasWidthMm, c.canvasHeightMm);
  svg += buf;
  std::snprintf(buf, sizeof buf,
                "<g fill=\"none\" stroke=\"black\" stroke-width=\"%g\" stroke-linecap=\"round\" "
                "stroke-linejoin=\"round\">\n",
                c.penWidthMm);
  svg += buf;
  for (const TracePolyline& p : sim.Trace()) {
    svg += "<polyline points=\"";
    for (size_t i = 0; i < p.x.size(); ++i) {
      double ax, ay;
      MachineToAreaMm(c, p.x[i], p.y[i], ax, ay);
      std::snprintf(buf, sizeof buf, "%s%.3f,%.3f", i ? " " : "", ax, ay);
      svg += buf;
    }
    svg += "\"/>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

std::string TraceJson(const Simulator& sim) {
  JsonWriter w;
  w.BeginObject().Key("units").String("machine mm, seconds").Key("polylines").BeginArray();
  for (const TracePolyline& p : sim.Trace()) {
    w.BeginArray();
    for (size_t i = 0; i < p.x.size(); ++i)
      w.BeginArray().Number(p.x[i], 4).Number(p.y[i], 4).Number(p.t[i], 4).EndArray();
    w.EndArray();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

namespace {

// Pen-down and pen-up length and lifts, of the plot or of one pen.
JsonWriter& PenFigures(JsonWriter& w, double downMm, double upMm, int64_t lifts) {
  return w.Key("pen_down_mm")
      .Number(downMm, 3)
      .Key("pen_up_mm")
      .Number(upMm, 3)
      .Key("pen_lifts")
      .Int(lifts);
}

}  // namespace

std::string ReportJson(const SimReport& r, const LinkStats* link) {
  JsonWriter w;
  w.BeginObject().Key("plot_seconds").Number(r.plotSeconds, 3);
  PenFigures(w, r.penDownMm, r.penUpMm, r.penLifts)
      .Key("lines_received")
      .Int(r.linesReceived)
      .Key("ok_replies")
      .Int(r.okReplies)
      .Key("error_replies")
      .Int(r.errorReplies)
      .Key("bytes_lost")
      .Int(r.bytesLost)
      .Key("starvation_seconds")
      .Number(r.starvationSeconds, 3)
      .Key("alarms")
      .Int(r.alarms)
      .Key("dwell_seconds")
      .Number(r.dwellSeconds, 3)
      .Key("stop_delay_seconds")
      .Number(r.stopDelaySeconds, 3)
      .Key("rx_high_water")
      .Int(r.rxHighWater);
  if (link)
    w.Key("link")
        .BeginObject()
        .Key("clients")
        .Int(link->clients)
        .Key("idle_wall_seconds")
        .Number(link->idleWallS, 3)
        .Key("held_wall_seconds")
        .Number(link->heldWallS, 3)
        .Key("holds")
        .Int(link->holds)
        .Key("grace_expired")
        .Int(link->graceExpired)
        .Key("writes")
        .Int(link->writes)
        .Key("reads")
        .Int(link->reads)
        .Key("served_wall_seconds")
        .Number(link->servedWallS, 3)
        .EndObject();
  if (!r.pens.empty()) {
    w.Key("pen_changes").Int(r.penChanges);
    w.Key("pens").BeginArray();
    for (const PenReport& p : r.pens) {
      w.BeginObject().Key("name").String(p.name);
      PenFigures(w, p.penDownMm, p.penUpMm, p.penLifts).Key("seconds").Number(p.seconds, 3);
      w.EndObject();
    }
    w.EndArray();
  }
  w.EndObject();
  return w.str() + "\n";
}

void WriteOutputs(const Simulator& sim, const SimConfig& config,
                  const std::optional<std::string>& png, const std::optional<std::string>& trace,
                  const std::optional<std::string>& report, const LinkStats* link) {
  if (png) WriteFileAtomic(*png, EncodePng(CanvasImage(sim)));
  if (trace) {
    bool json = trace->size() >= 5 && trace->substr(trace->size() - 5) == ".json";
    WriteFileAtomic(*trace, json ? TraceJson(sim) : TraceSvg(sim, config));
  }
  if (report) WriteFileAtomic(*report, ReportJson(sim.Report(), link));
}

}  // namespace penrelief::sim
