// A small streaming JSON writer for stats and stroke dumps: deterministic
// formatting (fixed decimals, keys in call order), no dependencies.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace penrelief {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // Names the next value inside an object.
  JsonWriter& Key(std::string_view key);
  // Writes a number with `decimals` digits after the point; NaN and infinities become null.
  JsonWriter& Number(double value, int decimals = 6);
  JsonWriter& Int(int64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& String(std::string_view value);
  JsonWriter& Null();

  // The document so far; complete once every Begin has its End.
  const std::string& str() const { return out_; }

 private:
  void BeforeValue();
  void AppendQuoted(std::string_view value);
  void Newline();
  struct Level {
    bool isObject;
    bool empty;
  };
  std::vector<Level> stack_;
  std::string out_;
  bool afterKey_ = false;
};

}  // namespace penrelief
