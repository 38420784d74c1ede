// Output folders as transactions (issue 14, docs/outputs.md "Output folder"): a run works in
// DIR.partial and only a completed run replaces DIR, so a run that fails, is killed, runs out
// of disk or meets another run in the same folder leaves the earlier results in DIR byte for
// byte; what cannot work (no room, no way to write) is refused before the first step.
#include "child_process.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fdemcl::testing::Child;
using fdemcl::testing::folder_contents;
using fdemcl::testing::Ran;
using fdemcl::testing::read_file;
using fdemcl::testing::write_file;
using namespace std::chrono_literals;

// Whether `vtu` is a whole VTK XML file: its header and its closing tag.
bool whole_vtu(const fs::path& vtu) {
  const std::string text = read_file(vtu);
  return text.find("<VTKFile type=\"UnstructuredGrid\"") != std::string::npos &&
         text.rfind("</VTKFile>") != std::string::npos &&
         text.rfind("</VTKFile>") + 16 > text.size();
}

class OutputFolderTest : public fdemcl::testing::TempFolderTest {
protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    fs::copy_file(fs::path(FDEMCL_SOURCE_DIR) / "cases/bar_wave/bar.geo", dir / "bar.geo");
    fdemcl::testing::ensure_pocl_cache();
    out = dir / "out";
    work = dir / "out.partial";
  }

  // The CLI tests' bar (40 triangles, 10 steps to 1 ms), with `edits` (from, to) applied.
  fs::path scene(const std::string& name,
                 const std::vector<std::pair<std::string, std::string>>& edits = {}) {
    std::string text = fdemcl::testing::small_bar_scene(name);
    for (const auto& [from, to] : edits)
      text = fdemcl::testing::edit(text, from, to);
    const fs::path file = dir / (name + ".toml");
    write_file(file, text);
    return file;
  }

  Ran run(const std::vector<std::string>& args) {
    return fdemcl::testing::run_fdemcl(args, dir / "log.txt");
  }

  // A completed run of the framed bar into `out`: the earlier results the tests protect.
  std::map<std::string, std::string> earlier_results() {
    const Ran r =
        run({"run", scene("first", {{"frame_interval = 0.0", "frame_interval = 5e-4"}}).string(),
             "--out", out.string(), "--quiet"});
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(fs::exists(out / "frames.pvd"));
    EXPECT_FALSE(fs::exists(work)) << "a completed run leaves no working folder";
    return folder_contents(out);
  }

  fs::path out, work; // the output folder and its working folder
};

// The fact: a completed rerun replaces every output of the run before it (its frames too, when
// it writes none) and keeps the files in the folder that no run writes.
TEST_F(OutputFolderTest, CompletedRerunReplacesTheOutputsAndKeepsTheUsersFiles) {
  earlier_results();
  write_file(out / "notes.txt", "the user's own notes");
  const Ran r = run({"run", scene("second").string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "frames.pvd"));
  EXPECT_FALSE(fs::exists(out / "frames"));
  EXPECT_NE(read_file(out / "summary.json").find("second.toml"), std::string::npos);
  EXPECT_EQ(read_file(out / "notes.txt"), "the user's own notes");
  EXPECT_FALSE(fs::exists(work));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find("out.replaced"), std::string::npos)
        << e.path() << " left behind";
}

// The fact: a rerun that goes unstable (a dt 2.5 times the stable step, forced) stops with exit
// 1, leaves its own outputs so far (summary status "unstable") in DIR.partial and says so, and
// DIR byte for byte as the earlier run left it.
TEST_F(OutputFolderTest, FailedRerunLeavesTheEarlierResultsUntouched) {
  const auto before = earlier_results();
  const Ran r =
      run({"run", scene("unstable", {{"end_time = 1e-3\n", "end_time = 1e-2\n"}}).string(), "--out",
           out.string(), "--quiet", "--force-dt", "--set", "run.dt=2.5e-4"});
  ASSERT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("results so far are in " + work.string()), std::string::npos) << r.output;
  EXPECT_EQ(folder_contents(out), before);
  EXPECT_NE(read_file(work / "summary.json").find("\"status\": \"unstable\""), std::string::npos)
      << read_file(work / "summary.json");
}

// The fact: a rerun killed with SIGKILL after it has written frames leaves DIR byte for byte as
// the earlier run left it; the next run completes and DIR then holds its outputs only.
TEST_F(OutputFolderTest, KilledRerunLeavesTheEarlierResultsUntouched) {
  const auto before = earlier_results();
  {
    Child child({"run",
                 scene("long", {{"end_time = 1e-3\n", "end_time = 100.0\n"},
                                {"frame_interval = 0.0", "frame_interval = 1e-3"}})
                     .string(),
                 "--out", out.string(), "--quiet"},
                dir / "killed.txt");
    ASSERT_TRUE(child.started());
    while (!fs::exists(work / "frames" / "triangles_0002.vtu")) {
      ASSERT_FALSE(child.ended()) << read_file(dir / "killed.txt");
      std::this_thread::sleep_for(2ms);
    }
    child.signal(SIGKILL);
    child.wait();
  }
  EXPECT_EQ(folder_contents(out), before);
  const Ran r = run({"run", scene("after").string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "frames")) << "frames of the killed run or of the first";
  EXPECT_NE(read_file(out / "summary.json").find("after.toml"), std::string::npos);
  EXPECT_FALSE(fs::exists(work));
}

// The fact: a second run into a folder a run is using is refused (exit 2, "in use"), whatever
// stage the first is at, and changes nothing of the first's.
TEST_F(OutputFolderTest, SecondRunIntoAFolderInUseIsRefused) {
  const auto before = earlier_results();
  Child first({"run", scene("long", {{"end_time = 1e-3\n", "end_time = 100.0\n"}}).string(),
               "--out", out.string(), "--quiet"},
              dir / "first.txt");
  ASSERT_TRUE(first.started());
  while (!fs::exists(work / ".fdemcl.lock")) {
    ASSERT_FALSE(first.ended()) << read_file(dir / "first.txt");
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(200ms); // past the folder's set-up, into the steps
  const Ran second = run({"run", scene("second").string(), "--out", out.string(), "--quiet"});
  EXPECT_EQ(second.code, 2) << second.output;
  EXPECT_NE(second.output.find("in use by another run"), std::string::npos) << second.output;
  EXPECT_FALSE(first.ended()) << read_file(dir / "first.txt");
  first.signal(SIGKILL);
  first.wait();
  EXPECT_EQ(folder_contents(out), before);
}

// A small file system of its own (tmpfs) at `mount_point`, unmounted when it goes; mounting needs
// root with CAP_SYS_ADMIN, which the test machines and CI have.
class SmallDisk {
public:
  SmallDisk(const fs::path& mount_point, int megabytes) : at_(mount_point) {
    fs::create_directories(at_);
    mounted_ = std::system(("mount -t tmpfs -o size=" + std::to_string(megabytes) + "m tmpfs " +
                            at_.string() + " 2>/dev/null")
                               .c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) std::system(("umount -l " + at_.string()).c_str());
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  bool mounted() const { return mounted_; }

  // Fills the disk with `file` until `slack` bytes are left (or none can be written).
  void fill(const fs::path& file, std::size_t slack) const {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) return;
    const std::string block(4096, 'x');
    while (free_bytes() > slack + block.size() &&
           std::fwrite(block.data(), 1, block.size(), f) == block.size())
      std::fflush(f);
    const std::size_t rest = free_bytes() > slack ? free_bytes() - slack : 0;
    std::fwrite(block.data(), 1, std::min(rest, block.size()), f);
    std::fclose(f);
  }

private:
  std::size_t free_bytes() const {
    std::error_code error;
    return fs::space(at_, error).available;
  }
  fs::path at_;
  bool mounted_ = false;
};

// The fact: a run whose disk fills while it runs (another program fills it after the run has
// written two frames) stops with exit 1 and a message naming the file it could not write; DIR
// keeps the earlier results byte for byte and the working folder holds no torn frame. The disk
// is left with no room, 2 kB and 20 kB of it, so the run stops at different writes.
TEST_F(OutputFolderTest, FullDiskLeavesTheEarlierResultsUntouched) {
  for (const std::size_t slack : {0, 2000, 20000}) {
    SCOPED_TRACE("slack " + std::to_string(slack) + " bytes");
    const SmallDisk disk(dir / "disk", 16);
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN)";
    out = dir / "disk" / "out";
    work = dir / "disk" / "out.partial";
    const auto before = earlier_results();
    const fs::path log = dir / ("full" + std::to_string(slack) + ".txt");
    // 20,000 steps, a frame and a sample every 1,000: outputs of about 0.7 MB, which fit
    Child child({"run",
                 scene("long", {{"end_time = 1e-3\n", "end_time = 2.0\n"},
                                {"frame_interval = 0.0", "frame_interval = 1e-2"},
                                {"history_interval = 1.0e-5", "history_interval = 1.0e-2"}})
                     .string(),
                 "--out", out.string(), "--quiet"},
                log);
    ASSERT_TRUE(child.started());
    while (!fs::exists(work / "frames" / "triangles_0001.vtu")) {
      ASSERT_FALSE(child.ended()) << read_file(log);
      std::this_thread::sleep_for(1ms);
    }
    disk.fill(dir / "disk" / "filler", slack);
    const int status = child.wait();
    const std::string output = read_file(log);
    std::printf("slack %zu bytes: %s", slack, output.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << output;
    EXPECT_EQ(WEXITSTATUS(status), 1) << output;
    EXPECT_NE(output.find(work.string()), std::string::npos) << output;
    EXPECT_EQ(folder_contents(out), before);
    for (const auto& e : fs::directory_iterator(work / "frames"))
      if (e.path().extension() == ".vtu") {
        EXPECT_TRUE(whole_vtu(e.path())) << e.path() << " torn";
      }
  }
}

// The fact: outputs no disk here can hold (a frame every 0.1 ms for 1e6 s: about 1e10 frames)
// are refused at the start, exit 2, with the estimate and what to change, and nothing is
// created.
TEST_F(OutputFolderTest, OutputsBeyondTheFreeSpaceAreRefusedAtTheStart) {
  const fs::path file = scene("huge", {{"end_time = 1e-3\n", "end_time = 1e6\n"},
                                       {"frame_interval = 0.0", "frame_interval = 1e-4"}});
  const Ran r = run({"run", file.string(), "--out", out.string(), "--quiet"});
  EXPECT_EQ(r.code, 2) << r.output;
  for (const char* text : {"--out", "need about", "frames of about", "output.frame_interval"})
    EXPECT_NE(r.output.find(text), std::string::npos) << text << " missing:\n" << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(work));
}

// The fact: a folder that cannot be created (below a regular file, or in /proc) is refused at
// the start with exit 2, naming it.
TEST_F(OutputFolderTest, FolderThatCannotBeWrittenIsRefusedAtTheStart) {
  write_file(dir / "a_file", "x");
  for (const fs::path& bad : {dir / "a_file" / "out", fs::path("/proc/fdemcl_test_out")}) {
    SCOPED_TRACE(bad.string());
    const Ran r = run({"run", scene("ok").string(), "--out", bad.string(), "--quiet"});
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("cannot"), std::string::npos) << r.output;
  }
}

} // namespace
