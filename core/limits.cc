#include "core/limits.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief {

std::string ReadFileLimited(const std::string& path, int64_t maxBytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) ThrowData(path + ": cannot read: " + std::strerror(errno));
  if (S_ISREG(st.st_mode) && st.st_size > maxBytes)
    throw LimitExceeded(Limit::InputBytes, path + ": " + std::to_string(st.st_size) +
                                               " bytes is over the input limit of " +
                                               std::to_string(maxBytes) + " bytes");
  std::string text = ReadFile(path);
  if (static_cast<int64_t>(text.size()) > maxBytes)
    throw LimitExceeded(Limit::InputBytes, path + ": more than the input limit of " +
                                               std::to_string(maxBytes) + " bytes");
  return text;
}

}  // namespace penrelief
