#include "toolpath/strokes_json.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/limits.h"
#include "core/safe_text.h"

namespace penrelief::toolpath {

namespace {

constexpr double kMmPerPt = 25.4 / 72.0;

// nlohmann-json's SAX events (its parser does not recurse) into a Drawing, as
// a state machine over the dump's shape: {"page_mm": [w, h], "width_unit":
// "pt"|"mm", "strokes": [{"class": C, "points": [[x, y, width], ...]}, ...]};
// other keys and values are skipped. Nesting past the depth limit is refused.
class StrokeSax : public nlohmann::json_sax<nlohmann::json> {
 public:
  StrokeSax(std::string_view text, const std::string& name, const InputLimits& limits)
      : text_(text), name_(name), limits_(limits) {}

  Drawing Finish() {
    if (!havePage_) ThrowData(name_ + ": no page_mm: not a penrelief stroke dump");
    return std::move(d_);
  }

  bool null() override { return Scalar("null"); }
  bool boolean(bool) override { return Scalar("a boolean"); }
  bool number_integer(number_integer_t v) override { return Number(static_cast<double>(v)); }
  bool number_unsigned(number_unsigned_t v) override { return Number(static_cast<double>(v)); }
  bool number_float(number_float_t v, const string_t&) override { return Number(v); }
  bool binary(binary_t&) override { return Scalar("binary data"); }
  bool string(string_t& s) override {
    switch (Top()) {
      case State::Skip:
        return true;
      case State::SkipValue:
        Pop();
        return true;
      case State::Value:
        if (key_ == "width_unit") {
          if (s == "pt")
            widthScale_ = kMmPerPt;
          else if (s == "mm")
            widthScale_ = 1.0;
          else
            Fail("width_unit", "is " + Quote(s) + ", not \"pt\" or \"mm\"");
        } else if (key_ == "class") {
          cls_ = s;
        } else {
          return Unexpected("a string");
        }
        Pop();
        return true;
      default:
        return Unexpected("a string");
    }
  }

  bool start_object(std::size_t) override {
    Deeper();
    switch (Top()) {
      case State::Start:
        stack_.back() = State::Root;
        return true;
      case State::Strokes:
        cls_ = "strokes";
        pts_.clear();
        widths_.clear();
        stack_.push_back(State::Stroke);
        return true;
      case State::Skip:
      case State::SkipValue:
        return Skip();
      default:
        return Unexpected("an object");
    }
  }
  bool key(string_t& k) override {
    if (Top() == State::Skip) return true;
    key_ = k;
    const State s = Top();
    if (s == State::Root && (k == "page_mm" || k == "strokes" || k == "width_unit"))
      stack_.push_back(State::Value);
    else if (s == State::Stroke && (k == "class" || k == "points"))
      stack_.push_back(State::Value);
    else
      stack_.push_back(State::SkipValue);
    return true;
  }
  bool end_object() override {
    --depth_;
    const State s = Top();
    if (s == State::Skip) return EndSkip();
    if (s == State::Stroke) EndStroke();
    Pop();
    return true;
  }
  bool start_array(std::size_t) override {
    Deeper();
    switch (Top()) {
      case State::Value:
        if (key_ == "page_mm") {
          stack_.back() = State::Page;
          page_.clear();
          return true;
        }
        if (key_ == "strokes") {
          stack_.back() = State::Strokes;
          strokeIndex_ = 0;
          return true;
        }
        if (key_ == "points") {
          stack_.back() = State::Points;
          pointIndex_ = 0;
          return true;
        }
        return Unexpected("an array");
      case State::Points:
        stack_.push_back(State::Point);
        point_.clear();
        return true;
      case State::Skip:
      case State::SkipValue:
        return Skip();
      default:
        return Unexpected("an array");
    }
  }
  bool end_array() override {
    --depth_;
    switch (Top()) {
      case State::Skip:
        return EndSkip();
      case State::Page:
        if (page_.size() != 2 || !(page_[0] > 0 && page_[1] > 0))
          Fail("page_mm", "must be two positive sizes");
        d_.pageWidthMm = page_[0];
        d_.pageHeightMm = page_[1];
        havePage_ = true;
        break;
      case State::Point:
        if (point_.size() != 3) Fail(PointPath(), "a point is [x, y, width]");
        if (point_[2] < 0) Fail(PointPath(), "a stroke width is negative");
        pts_.emplace_back(point_[0], point_[1]);
        widths_.push_back(static_cast<float>(point_[2] * widthScale_));
        ++pointIndex_;
        break;
      default:
        break;
    }
    Pop();
    return true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& ex) override {
    const size_t at = std::min(position > 0 ? position - 1 : 0, text_.size());
    const int line = 1 + static_cast<int>(std::count(
                             text_.begin(), text_.begin() + static_cast<ptrdiff_t>(at), '\n'));
    std::string what = ex.what();
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C: ..."
    if (size_t colon = what.find(": "); colon != std::string::npos) what = what.substr(colon + 2);
    ThrowData(name_ + ":" + std::to_string(line) + ": not valid JSON: " + EscapeControl(what));
  }

 private:
  enum class State { Start, Root, Value, SkipValue, Skip, Page, Strokes, Stroke, Points, Point };

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    ThrowData(name_ + ": " + where + ": " + what);
  }
  [[noreturn]] void FailLimit(Limit which, const std::string& where,
                              const std::string& what) const {
    throw LimitExceeded(which, name_ + ": " + where + ": " + what);
  }
  std::string StrokePath() const { return "strokes[" + std::to_string(strokeIndex_) + "]"; }
  std::string PointPath() const {
    return StrokePath() + ".points[" + std::to_string(pointIndex_) + "]";
  }
  State Top() const { return stack_.back(); }
  void Pop() {
    stack_.pop_back();
    if (stack_.empty()) stack_.push_back(State::Start);
  }
  void Deeper() {
    if (++depth_ > limits_.maxDepth)
      throw LimitExceeded(Limit::Depth, name_ +
                                            ": arrays and objects nest deeper than the limit of " +
                                            std::to_string(limits_.maxDepth));
  }
  // Enters a skipped object or array (counted, not kept on the stack).
  bool Skip() {
    if (Top() != State::Skip) stack_.back() = State::Skip;
    ++skipDepth_;
    return true;
  }
  bool EndSkip() {
    if (--skipDepth_ == 0) Pop();
    return true;
  }
  bool Scalar(const char* what) {
    const State s = Top();
    if (s == State::Skip) return true;
    if (s == State::SkipValue) {
      Pop();
      return true;
    }
    return Unexpected(what);
  }
  bool Number(double v) {
    switch (Top()) {
      case State::Skip:
        return true;
      case State::SkipValue:
        Pop();
        return true;
      case State::Page:
        if (!std::isfinite(v)) Fail("page_mm", "a number is not finite");
        page_.push_back(v);
        return true;
      case State::Point:
        if (!std::isfinite(v)) Fail(PointPath(), "a number is not finite");
        if (point_.size() == 3) Fail(PointPath(), "a point is [x, y, width]");
        point_.push_back(v);
        return true;
      default:
        return Unexpected("a number");
    }
  }
  bool Unexpected(const char* what) {
    std::string where = Top() == State::Start ? "the document"
                        : stack_.size() >= 4  ? StrokePath()
                        : key_.empty()        ? "the document"
                                              : Quote(key_);
    if (Top() == State::Points || Top() == State::Point) where = PointPath();
    Fail(where, std::string(what) + " is not expected here");
  }
  void EndStroke() {
    if (stack_.size() != 3) return;
    auto [it, added] = layerOf_.try_emplace(cls_, static_cast<uint16_t>(d_.layers.size()));
    if (added) {
      if (d_.layers.size() >= 65535) Fail(StrokePath(), "more than 65535 stroke classes");
      d_.layers.push_back(cls_);
    }
    if (pts_.size() >= 2) {
      if (static_cast<int64_t>(d_.pts.size() + pts_.size()) > limits_.maxPoints)
        FailLimit(
            Limit::Points, StrokePath(),
            "the drawing passes the limit of " + std::to_string(limits_.maxPoints) + " points");
      d_.lines.push_back(
          {static_cast<uint32_t>(d_.pts.size()), static_cast<uint32_t>(pts_.size()), it->second});
      d_.pts.insert(d_.pts.end(), pts_.begin(), pts_.end());
      d_.widthMm.insert(d_.widthMm.end(), widths_.begin(), widths_.end());
    }
    ++strokeIndex_;
  }

  std::string_view text_;
  const std::string& name_;
  const InputLimits& limits_;
  std::vector<State> stack_{State::Start};
  int depth_ = 0;
  int64_t skipDepth_ = 0;
  std::string key_;
  Drawing d_;
  bool havePage_ = false;
  double widthScale_ = kMmPerPt;
  std::vector<double> page_, point_;
  std::string cls_;
  std::vector<glm::dvec2> pts_;
  std::vector<float> widths_;
  std::map<std::string, uint16_t> layerOf_;
  size_t strokeIndex_ = 0, pointIndex_ = 0;
};

}  // namespace

Drawing ParseStrokesJson(std::string_view text, const std::string& name,
                         const InputLimits& limits) {
  if (static_cast<int64_t>(text.size()) > limits.maxInputBytes)
    throw LimitExceeded(Limit::InputBytes, name + ": " + std::to_string(text.size()) +
                                               " bytes is over the input limit of " +
                                               std::to_string(limits.maxInputBytes) + " bytes");
  StrokeSax sax(text, name, limits);
  nlohmann::json::sax_parse(text.begin(), text.end(), &sax);
  return sax.Finish();
}

Drawing ReadStrokesJson(const std::string& path, const InputLimits& limits) {
  return ParseStrokesJson(ReadFileLimited(path, limits.maxInputBytes), path, limits);
}

}  // namespace penrelief::toolpath
