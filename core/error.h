// Error policy for input problems: one exception type, thrown only at I/O and
// config edges, caught once in main, printed as one line with an exit code.
#pragma once

#include <stdexcept>
#include <string>

namespace penrelief {

// Exit codes are part of the command-line contract.
enum class ErrorKind {
  Data = 1,   // the data is bad: missing or damaged DEM, all void, view outside the DEM
  Usage = 2,  // the request is bad: flags, scene keys, out-of-range parameters
};

// An input error; what() is one line that names the input and what is wrong.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }
  int exitCode() const { return static_cast<int>(kind_); }

 private:
  ErrorKind kind_;
};

[[noreturn]] inline void ThrowUsage(const std::string& message) {
  throw Error(ErrorKind::Usage, message);
}
[[noreturn]] inline void ThrowData(const std::string& message) {
  throw Error(ErrorKind::Data, message);
}

}  // namespace penrelief
