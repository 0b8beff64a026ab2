#include "bench/table.h"

#include <algorithm>
#include <cstdio>

namespace penrelief::bench {

std::string Table::Markdown() const {
  std::vector<size_t> width(columns_.size());
  for (size_t c = 0; c < columns_.size(); ++c) {
    width[c] = columns_[c].size();
    for (const auto& r : rows_) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (size_t c = 0; c < cells.size(); ++c)
      s += " " + std::string(width[c] - cells[c].size(), ' ') + cells[c] + " |";
    return s + "\n";
  };
  std::string out = line(columns_) + "|";
  for (size_t c = 0; c < columns_.size(); ++c) out += std::string(width[c] + 1, '-') + ":|";
  out += "\n";
  for (const auto& r : rows_) out += line(r);
  return out;
}

std::string Table::Csv() const {
  // RFC 4180: a cell with a comma or a quote is quoted, its quotes doubled.
  auto cell = [](const std::string& v) {
    if (v.find_first_of(",\"") == std::string::npos) return v;
    std::string q = "\"";
    for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (size_t c = 0; c < cells.size(); ++c) s += (c ? "," : "") + cell(cells[c]);
    return s + "\n";
  };
  std::string out = line(columns_);
  for (const auto& r : rows_) out += line(r);
  return out;
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Ms(const std::vector<double>& seconds) {
  return Fixed(1e3 * Median(seconds), 1);
}

}  // namespace penrelief::bench
