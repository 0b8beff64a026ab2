#include "toolpath/svg_input.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/safe_text.h"
#include "toolpath/svg_path.h"
#include "toolpath/svg_style.h"
#include "toolpath/svg_xml.h"

namespace penrelief::toolpath {
namespace {

using svg::Affine;
using svg::ApplyStyle;
using svg::kMmPerPx;
using svg::Length;
using svg::PageLength;
using svg::ParsePathData;
using svg::ParseTransform;
using svg::PolylineSink;
using svg::ReadXml;
using svg::Scanner;
using svg::Source;
using svg::Style;
using svg::Trim;
using svg::ViewBox;
using svg::ViewBoxTransform;
using svg::XmlAttr;
using svg::XmlNode;

constexpr int kMaxUseDepth = 32;
constexpr double kMinToleranceMm = 1e-6;

struct Context {
  Affine ctm;  // user space to page mm
  Style style;
  glm::dvec2 viewport{0};  // user units, for percentages
  int layer = -1;          // -1: the default layer
  int useDepth = 0;
};

std::string_view LocalName(std::string_view n) {
  if (n.substr(0, 4) == "svg:") n.remove_prefix(4);
  return n;
}

class SvgReader {
 public:
  SvgReader(const std::vector<XmlNode>& nodes, const std::string& name,
            const SvgReadOptions& options)
      : nodes_(nodes), name_(name), src_(name), options_(options) {
    tol_ = std::max(options.flattenToleranceMm, kMinToleranceMm);
    if (!(options.flattenToleranceMm > 0))
      ThrowUsage("flatten tolerance must be positive, got " +
                 std::to_string(options.flattenToleranceMm));
    for (uint32_t i = 0; i < nodes_.size(); ++i)
      if (const XmlAttr* id = nodes_[i].Find("id")) ids_.emplace(id->value, i);
  }

  Drawing Read() {
    const XmlNode& root = nodes_[0];
    if (LocalName(root.name) != "svg")
      src_.Fail(root.line, "the root element is <" + root.name + ">, not <svg>");
    std::optional<std::array<double, 4>> vb = ViewBox(src_, root);
    std::optional<double> w = PageLength(src_, root, "width"), h = PageLength(src_, root, "height");
    if (vb) {
      const double aspect = (*vb)[3] / (*vb)[2];
      if (!w && !h) w = (*vb)[2] * kMmPerPx, h = (*vb)[3] * kMmPerPx;
      if (!w) w = *h / aspect;
      if (!h) h = *w * aspect;
    } else if (!w || !h) {
      src_.Fail(root.line, "no page size: <svg> has no width and height and no viewBox");
    }
    drawing_.pageWidthMm = *w;
    drawing_.pageHeightMm = *h;
    Context ctx;
    if (vb) {
      ctx.ctm = ViewBoxTransform(src_, root, *vb, *w, *h);
      ctx.viewport = {(*vb)[2], (*vb)[3]};
    } else {
      ctx.ctm = Affine::Scale(kMmPerPx, kMmPerPx);
      ctx.viewport = glm::dvec2(*w, *h) / kMmPerPx;
    }
    Walk(0, ctx);
    return std::move(drawing_);
  }

 private:
  void WarnOnce(bool& warned, const std::string& what) {
    if (warned) return;
    warned = true;
    std::cerr << name_ << ": warning: " << what << "\n";
  }

  uint16_t LayerIndex(const std::string& name) {
    auto it = std::find(drawing_.layers.begin(), drawing_.layers.end(), name);
    if (it != drawing_.layers.end()) return static_cast<uint16_t>(it - drawing_.layers.begin());
    if (drawing_.layers.size() >= 65535) ThrowData(name_ + ": more than 65535 layers");
    drawing_.layers.push_back(name);
    return static_cast<uint16_t>(drawing_.layers.size() - 1);
  }

  // One element to visit with the context its parent gives it.
  struct Visit {
    uint32_t idx;
    Context ctx;
    bool topLevel;
  };

  // Visits the tree depth first in document order, with an explicit stack (no
  // recursion: nesting is bounded only by the depth limit).
  void Walk(uint32_t root, const Context& rootCtx) {
    std::vector<Visit> stack{{root, rootCtx, false}};
    while (!stack.empty()) {
      Visit v = std::move(stack.back());
      stack.pop_back();
      VisitOne(v, stack);
    }
  }

  // Pushes `children` of a node in reverse, so that they pop in order.
  static void PushChildren(std::vector<Visit>& stack, const std::vector<uint32_t>& children,
                           const Context& ctx, bool topLevel) {
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      stack.push_back({*it, ctx, topLevel});
  }

  void VisitOne(const Visit& v, std::vector<Visit>& stack) {
    const uint32_t idx = v.idx;
    const Context& parent = v.ctx;
    const XmlNode& n = nodes_[idx];
    const std::string_view tag = LocalName(n.name);
    if (tag == "text") return WarnOnce(warnedText_, "text is not plotted (convert it to paths)");
    if (tag == "style") return WarnOnce(warnedStyle_, "style sheets (<style>) are not applied");
    static constexpr std::string_view kContainers[] = {"svg", "g", "a", "switch", "use"};
    static constexpr std::string_view kShapes[] = {"path", "line",   "polyline", "polygon",
                                                   "rect", "circle", "ellipse"};
    const bool container =
        std::find(std::begin(kContainers), std::end(kContainers), tag) != std::end(kContainers);
    const bool shape = std::find(std::begin(kShapes), std::end(kShapes), tag) != std::end(kShapes);
    if (!container && !shape) return;  // defs, clipPath, mask, symbol, metadata, unknown

    Context ctx = parent;
    if (!ApplyStyle(src_, n, ctx.style, parent.viewport)) return;
    ctx.ctm = parent.ctm * ParseTransform(src_, n);

    if (shape) return DrawShape(n, tag, ctx);
    if (tag == "svg" && idx != 0) {
      ctx.ctm = ctx.ctm * Affine::Translate(Length(src_, n, "x", parent.viewport.x),
                                            Length(src_, n, "y", parent.viewport.y));
      double w = Length(src_, n, "width", parent.viewport.x, parent.viewport.x);
      double h = Length(src_, n, "height", parent.viewport.y, parent.viewport.y);
      if (auto vb = ViewBox(src_, n)) {
        if (w > 0 && h > 0) ctx.ctm = ctx.ctm * ViewBoxTransform(src_, n, *vb, w, h);
        ctx.viewport = {(*vb)[2], (*vb)[3]};
      } else {
        ctx.viewport = {w, h};
      }
    }
    if (tag == "use") return Use(n, ctx, stack);
    if (tag == "g" && v.topLevel) {
      const XmlAttr* mode = n.Find("inkscape:groupmode");
      if (mode && mode->value == "layer") {
        const XmlAttr* label = n.Find("inkscape:label");
        if (!label) label = n.Find("id");
        ctx.layer = LayerIndex(label ? label->value
                                     : "layer " + std::to_string(drawing_.layers.size() + 1));
      }
    }
    if (tag == "switch") {
      for (uint32_t child : n.children) {
        const XmlNode& c = nodes_[child];
        if (LocalName(c.name) == "foreignObject" || c.Find("requiredExtensions")) continue;
        stack.push_back({child, ctx, false});
        break;
      }
      return;
    }
    PushChildren(stack, n.children, ctx, idx == 0);
  }

  void Use(const XmlNode& n, Context& ctx, std::vector<Visit>& stack) {
    const XmlAttr* href = n.Find("href");
    if (!href) href = n.Find("xlink:href");
    if (!href) return;
    std::string_view ref = Trim(href->value);
    auto it = ref.size() > 1 && ref[0] == '#' ? ids_.find(std::string(ref.substr(1))) : ids_.end();
    if (it == ids_.end())
      return WarnOnce(warnedUse_, "<use> of " + Quote(ref) +
                                      " skipped: only references within the file are read");
    if (++ctx.useDepth > kMaxUseDepth)
      src_.Fail(n.line, "<use> references nest too deep (more than " +
                            std::to_string(kMaxUseDepth) + ": a reference cycle?)");
    if (++useCopies_ > options_.limits.maxUseCopies)
      src_.FailLimit(Limit::UseCopies, n.line,
                     "<use> makes more than the limit of " +
                         std::to_string(options_.limits.maxUseCopies) + " copies in all");
    ctx.ctm = ctx.ctm * Affine::Translate(Length(src_, n, "x", ctx.viewport.x),
                                          Length(src_, n, "y", ctx.viewport.y));
    const XmlNode& target = nodes_[it->second];
    if (LocalName(target.name) != "symbol") {
      stack.push_back({it->second, ctx, false});
      return;
    }
    if (!ApplyStyle(src_, target, ctx.style, ctx.viewport)) return;
    if (auto vb = ViewBox(src_, target)) {
      double w = Length(src_, n, "width", ctx.viewport.x, 0),
             h = Length(src_, n, "height", ctx.viewport.y, 0);
      if (w > 0 && h > 0) ctx.ctm = ctx.ctm * ViewBoxTransform(src_, target, *vb, w, h);
      ctx.viewport = {(*vb)[2], (*vb)[3]};
    }
    PushChildren(stack, target.children, ctx, false);
  }

  // The outline of shape `n` into `sink`, in its user space.
  void Outline(const XmlNode& n, std::string_view tag, const Context& ctx,
               PolylineSink& sink) const {
    const glm::dvec2 vp = ctx.viewport;
    const double diag = glm::length(vp) / std::sqrt(2.0);
    if (tag == "path") {
      if (const XmlAttr* d = n.Find("d")) ParsePathData(src_, n, *d, sink);
    } else if (tag == "line") {
      sink.MoveTo({Length(src_, n, "x1", vp.x), Length(src_, n, "y1", vp.y)});
      sink.LineTo({Length(src_, n, "x2", vp.x), Length(src_, n, "y2", vp.y)});
    } else if (tag == "polyline" || tag == "polygon") {
      if (const XmlAttr* a = n.Find("points")) {
        Scanner sc{a->value};
        bool first = true;
        while (!sc.AtEnd()) {
          glm::dvec2 p;
          if (!sc.Number(p.x)) src_.FailIn(n, *a, sc.pos, "expected a number");
          if (!sc.Number(p.y)) src_.FailIn(n, *a, sc.pos, "expected a y coordinate");
          if (first)
            sink.MoveTo(p);
          else
            sink.LineTo(p);
          first = false;
        }
        if (tag == "polygon") sink.Close();
      }
    } else if (tag == "rect") {
      const double x = Length(src_, n, "x", vp.x), y = Length(src_, n, "y", vp.y);
      const double w = Length(src_, n, "width", vp.x), h = Length(src_, n, "height", vp.y);
      if (!(w > 0 && h > 0)) return;
      std::optional<double> rx, ry;
      if (const XmlAttr* a = n.Find("rx"); a && Trim(a->value) != "auto")
        rx = Length(src_, n, "rx", vp.x);
      if (const XmlAttr* a = n.Find("ry"); a && Trim(a->value) != "auto")
        ry = Length(src_, n, "ry", vp.y);
      if (!rx) rx = ry;
      if (!ry) ry = rx;
      const double rxc = std::clamp(rx.value_or(0), 0.0, w / 2);
      const double ryc = std::clamp(ry.value_or(0), 0.0, h / 2);
      if (rxc > 0 && ryc > 0) {
        const bool straightX = w > 2 * rxc, straightY = h > 2 * ryc;
        sink.MoveTo({x + rxc, y});
        if (straightX) sink.LineTo({x + w - rxc, y});
        sink.ArcTo({x + w - rxc, y + ryc}, rxc, ryc, 0, -std::numbers::pi / 2, std::numbers::pi / 2,
                   {x + w, y + ryc});
        if (straightY) sink.LineTo({x + w, y + h - ryc});
        sink.ArcTo({x + w - rxc, y + h - ryc}, rxc, ryc, 0, 0, std::numbers::pi / 2,
                   {x + w - rxc, y + h});
        if (straightX) sink.LineTo({x + rxc, y + h});
        sink.ArcTo({x + rxc, y + h - ryc}, rxc, ryc, 0, std::numbers::pi / 2, std::numbers::pi / 2,
                   {x, y + h - ryc});
        if (straightY) sink.LineTo({x, y + ryc});
        sink.ArcTo({x + rxc, y + ryc}, rxc, ryc, 0, std::numbers::pi, std::numbers::pi / 2,
                   {x + rxc, y});
      } else {
        sink.MoveTo({x, y});
        sink.LineTo({x + w, y});
        sink.LineTo({x + w, y + h});
        sink.LineTo({x, y + h});
      }
      sink.Close();
    } else {  // circle, ellipse
      const glm::dvec2 c(Length(src_, n, "cx", vp.x), Length(src_, n, "cy", vp.y));
      double rx = 0, ry = 0;
      if (tag == "circle") {
        rx = ry = Length(src_, n, "r", diag);
      } else {
        const XmlAttr* ax = n.Find("rx");
        const XmlAttr* ay = n.Find("ry");
        bool autoX = !ax || Trim(ax->value) == "auto", autoY = !ay || Trim(ay->value) == "auto";
        rx = autoX ? 0 : Length(src_, n, "rx", vp.x);
        ry = autoY ? 0 : Length(src_, n, "ry", vp.y);
        if (autoX) rx = ry;
        if (autoY) ry = rx;
      }
      if (!(rx > 0 && ry > 0)) return;
      sink.MoveTo(c + glm::dvec2(rx, 0));
      sink.ArcTo(c, rx, ry, 0, 0, 2 * std::numbers::pi, c + glm::dvec2(rx, 0));
      sink.Close();
    }
  }

  void DrawShape(const XmlNode& n, std::string_view tag, const Context& ctx) {
    if (ctx.style.strokeNone || ctx.style.hidden) return;
    PolylineSink sink(ctx.ctm, tol_,
                      options_.limits.maxPoints - static_cast<int64_t>(drawing_.pts.size()));
    try {
      Outline(n, tag, ctx, sink);
    } catch (const PolylineSink::OverBudget&) {
      src_.FailLimit(Limit::Points, n.line,
                     "the drawing passes the limit of " +
                         std::to_string(options_.limits.maxPoints) + " points");
    }
    std::vector<std::vector<glm::dvec2>>& lines = sink.Lines();
    if (lines.empty()) return;
    const float width =
        ctx.style.strokeWidth
            ? static_cast<float>(*ctx.style.strokeWidth * std::sqrt(std::abs(ctx.ctm.Det())))
            : static_cast<float>(options_.defaultWidthMm);
    const uint16_t layer =
        ctx.layer >= 0 ? static_cast<uint16_t>(ctx.layer) : LayerIndex("default");
    for (const std::vector<glm::dvec2>& line : lines) drawing_.Add(layer, line, width);
  }

  const std::vector<XmlNode>& nodes_;
  const std::string& name_;
  Source src_;
  const SvgReadOptions& options_;
  double tol_ = 0.01;
  std::unordered_map<std::string, uint32_t> ids_;
  Drawing drawing_;
  bool warnedText_ = false, warnedStyle_ = false, warnedUse_ = false;
  int64_t useCopies_ = 0;
};

}  // namespace

Drawing ParseSvgDrawing(std::string_view text, const std::string& name,
                        const SvgReadOptions& options) {
  if (static_cast<int64_t>(text.size()) > options.limits.maxInputBytes)
    throw LimitExceeded(Limit::InputBytes, name + ": " + std::to_string(text.size()) +
                                               " bytes is over the input limit of " +
                                               std::to_string(options.limits.maxInputBytes) +
                                               " bytes");
  std::vector<XmlNode> nodes = ReadXml(text, name, options.limits);
  return SvgReader(nodes, name, options).Read();
}

Drawing ReadSvgDrawing(const std::string& path, const SvgReadOptions& options) {
  return ParseSvgDrawing(ReadFileLimited(path, options.limits.maxInputBytes), path, options);
}

}  // namespace penrelief::toolpath
