// Output files appear whole or not at all: bytes go to a temporary file in the
// destination folder, which is then renamed over the destination.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace penrelief {

// Throws a usage Error naming `path` when its folder is missing or not writable,
// so a run can refuse a bad output path before doing any work.
void CheckOutputPath(const std::string& path, std::string_view what);

// What a file written by WriteFileAtomic survives whole (the old one or the new).
enum class Durability {
  PowerLoss,     // fsync before the rename: a crash of the system too
  ProcessCrash,  // no fsync: the page cache keeps it when this process dies (SIGKILL)
};

// Writes `bytes` to `path` atomically (temporary file, fsync unless
// ProcessCrash, rename). Throws a data Error naming the path when the write
// fails; no partial file is left. The first write to a path in a process
// removes the temporary files of writers to it that have died (path.tmp.PID.*).
void WriteFileAtomic(const std::string& path, std::string_view bytes,
                     Durability durability = Durability::PowerLoss);
// The same for a file made of `pieces` in order.
void WriteFileAtomic(const std::string& path, std::span<const std::string> pieces,
                     Durability durability = Durability::PowerLoss);

// Reads a whole file; throws a data Error naming the path when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace penrelief
