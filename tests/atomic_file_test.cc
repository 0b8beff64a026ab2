// Atomic output files: the whole file or none, and what a killed writer left
// behind is cleared by the next writer to the same path.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// A pid that was a process and is no longer one: a child that has exited and been reaped.
pid_t DeadPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

TEST(AtomicFile, ADeadWritersTemporaryIsRemovedAndALiveOnesKept) {
  test::ScratchDir dir;
  const std::string out = dir.File("job.journal");
  const std::string dead = out + ".tmp." + std::to_string(DeadPid()) + ".a1b2c3";
  const std::string live = out + ".tmp." + std::to_string(getppid()) + ".d4e5f6";
  const std::string other = dir.File("other.journal.tmp." + std::to_string(DeadPid()) + ".g7h8i9");
  const std::string notOurs = out + ".tmp.notes";
  for (const std::string& p : {dead, live, other, notOurs}) std::ofstream(p) << "half";
  WriteFileAtomic(out, "whole\n");
  EXPECT_EQ(ReadFile(out), "whole\n");
  EXPECT_FALSE(std::filesystem::exists(dead)) << "a SIGKILLed writer's leftover";
  EXPECT_TRUE(std::filesystem::exists(live)) << "a running writer's file";
  EXPECT_TRUE(std::filesystem::exists(other)) << "another path's leftover";
  EXPECT_TRUE(std::filesystem::exists(notOurs));
  size_t temporaries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    temporaries += e.path().filename().string().starts_with("job.journal.tmp.");
  EXPECT_EQ(temporaries, 2u) << "the write's own temporary is gone";
}

TEST(AtomicFile, PiecesAppearWholeOnlyAtCommitAndAnUncommittedFileLeavesNothing) {
  test::ScratchDir dir;
  const std::string out = dir.File("drawing.svg");
  WriteFileAtomic(out, "old\n");
  // 6 MiB in 64 KiB pieces, so the file is synced behind as it is written.
  std::string expected;
  {
    AtomicFile file(out);
    for (int k = 0; k < 96; ++k) {
      const std::string piece(size_t{1} << 16, static_cast<char>('a' + k % 26));
      file.Append(piece);
      expected += piece;
      if (k == 50) {
        EXPECT_EQ(ReadFile(out), "old\n") << "the old file stays until Commit";
      }
    }
    file.Commit();
  }
  EXPECT_EQ(ReadFile(out), expected);
  {
    AtomicFile file(out);
    file.Append(std::string(size_t{3} << 20, 'x'));
  }  // destroyed uncommitted, say by an exception while the other outputs were encoded
  EXPECT_EQ(ReadFile(out), expected);
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u) << "no temporary is left";
}

TEST(AtomicFile, AFileThatCannotBeMadeNamesThePath) {
  test::ScratchDir dir;
  const std::string out = dir.File("missing/drawing.svg");
  std::string msg;
  try {
    AtomicFile file(out);
  } catch (const Error& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(out + ": cannot create temporary file"), std::string::npos) << msg;
}
}  // namespace
}  // namespace penrelief
