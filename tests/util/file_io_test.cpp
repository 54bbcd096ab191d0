// Atomic writes and what a killed writer leaves behind.
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;

TEST(FileIo, StaleTemporariesOfKilledWritersAreRemovedAndNothingElse) {
  tt::test::TempDir dir;
  fs::create_directories(dir / "iter_01" / ".tt_export_123" / "x");
  for (const fs::path& p : {dir / "steps.json.tmp123456", dir / "iter_01" / "mesh.ply.tmp9", dir / "iter_01" / ".tt_export_123" / "x" / "a",
                           dir / "steps.json", dir / "notes.tmp", dir / "iter_01" / "mesh.ply", dir / "x.tmp12a"})
    std::ofstream(p) << "x";
  EXPECT_EQ(tt::remove_stale_temporaries(dir.path()), 3);
  EXPECT_FALSE(fs::exists(dir / "steps.json.tmp123456"));
  EXPECT_FALSE(fs::exists(dir / "iter_01" / "mesh.ply.tmp9"));
  EXPECT_FALSE(fs::exists(dir / "iter_01" / ".tt_export_123"));
  for (const fs::path& p : {dir / "steps.json", dir / "notes.tmp", dir / "iter_01" / "mesh.ply", dir / "x.tmp12a"}) EXPECT_TRUE(fs::exists(p)) << p;
}

TEST(FileIo, AnAtomicWriteReplacesTheFileWhole) {
  tt::test::TempDir dir;
  tt::write_file_atomic(dir / "a" / "f.txt", "first");
  tt::write_file_atomic(dir / "a" / "f.txt", "second");
  EXPECT_EQ(tt::read_file(dir / "a" / "f.txt"), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "a")) ++files;
  EXPECT_EQ(files, 1);
  std::ofstream(dir / "plain") << "x";
  EXPECT_THROW(tt::write_file_atomic(dir / "plain" / "f.txt", "x"), fs::filesystem_error);
}
