// A benchmark result table, printed as Markdown and written as CSV.
#pragma once

#include <string>
#include <vector>

namespace penrelief::bench {

class Table {
 public:
  explicit Table(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  // Adds a row of already formatted cells (one per column).
  void Add(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string Markdown() const;
  std::string Csv() const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// Fixed-point formatting for table cells.
std::string Fixed(double v, int decimals);

// The median of a sample (the benchmark quotes medians: the machine is shared and noisy).
double Median(std::vector<double> v);

// The median of times in seconds, as milliseconds to 0.1 for a table cell.
std::string Ms(const std::vector<double>& seconds);

}  // namespace penrelief::bench
