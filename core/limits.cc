#include "core/limits.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief {

std::string ReadFileLimited(const std::string& path, int64_t maxBytes, std::string_view option) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) ThrowData(path + ": cannot read: " + std::strerror(errno));
  if (S_ISREG(st.st_mode) && st.st_size > maxBytes)
    ThrowData(path + ": " + std::to_string(st.st_size) + " bytes is over the input limit of " +
              std::to_string(maxBytes) + " bytes (raise it with " + std::string(option) + ")");
  std::string text = ReadFile(path);
  if (static_cast<int64_t>(text.size()) > maxBytes)
    ThrowData(path + ": more than the input limit of " + std::to_string(maxBytes) +
              " bytes (raise it with " + std::string(option) + ")");
  return text;
}

}  // namespace penrelief
