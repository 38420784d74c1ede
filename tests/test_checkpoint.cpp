// Checkpoints and restart (issue 14, docs/outputs.md "Checkpoints"): a small blast scene with
// gas, contact and frames, run by the fdemcl binary, killed with SIGKILL at a random moment
// after a checkpoint three times in a row and resumed each time, ends with bitwise the
// histories, fragments, frames and summary physics of an uninterrupted run; SIGINT and SIGTERM
// write a checkpoint and stop with status "interrupted"; only the newest two checkpoints stay; a
// checkpoint of another scene, precision or version, or a path that is none, is refused with
// exit 2 and says why, and leaves the folder as it was.
#include "checkpoint.hpp"
#include "child_process.hpp"
#include "json.hpp"
#include "output_folder.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <random>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <vector>

namespace fdemcl {
namespace {

namespace fs = std::filesystem;
using fdemcl::testing::Child;
using fdemcl::testing::Ran;
using fdemcl::testing::read_file;
using fdemcl::testing::run_fdemcl;
using namespace std::chrono_literals;

// tests/data/blast_small.geo (3 m x 3 m, one hole with gas 1 m below the free face, every
// interior edge a linear joint): about 5 s of steps on two CPU cores, a checkpoint every
// 4e-4 s of its 4e-3 s (about 0.5 s of wall time apart) and a frame every 5e-4 s.
std::string blast_scene(const std::string& extra_output = "") {
  return R"([run]
name = "checkpoint_blast"
end_time = 4.0e-3
precision = "double"
status_interval = 50
)" + testing::small_blast_rock("blast_small.geo") +
         R"([initial_stress]
type = "geostatic"
surface_y = 1.0
k0 = 0.5
[gravity]
g = [0.0, -9.81]
[[borehole]]
curve = "hole"
center = [0.0, 0.0]
radius = 0.05
peak_pressure = 0.2e9
gas = true
refresh_interval = 4
[[monitor]]
name = "A"
point = [0.0, 0.99]
[output]
history_interval = 2.0e-5
frame_interval = 5.0e-4
checkpoint_interval = 4.0e-4
)" + extra_output;
}

// A few steps of an elastic block: checkpoints to test the refusals on.
std::string small_scene() {
  return R"([run]
name = "checkpoint_small"
end_time = 2.0e-3
precision = "double"
status_interval = 10
[mesh]
file = ")" FDEMCL_SOURCE_DIR R"(/tests/data/square.geo"
size = 0.25
[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
[[boundary]]
curve = "bottom"
type = "fixed"
fix = "xy"
[[initial_velocity]]
region = "rock"
v = [0.0, 1.0]
[output]
history_interval = 1.0e-4
frame_interval = 0.0
checkpoint_interval = 2.0e-4
)";
}

int newest_sequence(const fs::path& out) {
  const auto all = list_checkpoints(out);
  return all.empty() ? 0 : all.back().first;
}

// The working folder of a run into `out`, where a run that has not completed keeps its outputs.
fs::path working(const fs::path& out) {
  return staging_folder(out);
}

// summary.json without what measures the run rather than its physics (as
// tools/compare_outputs.py: timings, shares, memory, and what this run's checkpoints were).
Json physics(Json j) {
  if (!j.is_object()) return j;
  Json out = Json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    static const std::vector<std::string> skip = {"wall_time",
                                                  "steps_per_second",
                                                  "element_updates_per_second",
                                                  "kernel_time_share",
                                                  "phase_time_share",
                                                  "phase_seconds",
                                                  "device_memory_bytes",
                                                  "share_of_step_time",
                                                  "broad_phase_seconds",
                                                  "broad_phase_seconds_per_rebuild",
                                                  "checkpoint"};
    if (std::find(skip.begin(), skip.end(), it.key()) == skip.end())
      out[it.key()] = physics(it.value());
  }
  return out;
}

// What differs between two output folders: histories.csv (every line but the wall time),
// fragments.csv, frames.pvd and the frames, byte for byte, and summary.json's physics.
std::vector<std::string> differences(const fs::path& a, const fs::path& b) {
  std::vector<std::string> out;
  const auto without_wall_time = [](const std::string& text) {
    std::istringstream in(text);
    std::string kept;
    for (std::string line; std::getline(in, line);)
      if (!line.starts_with("# wall_time")) kept += line + "\n";
    return kept;
  };
  if (without_wall_time(read_file(a / "histories.csv")) !=
      without_wall_time(read_file(b / "histories.csv")))
    out.push_back("histories.csv");
  std::vector<std::string> files{"fragments.csv", "frames.pvd"};
  for (const fs::path& dir : {a, b})
    if (fs::is_directory(dir / "frames"))
      for (const auto& e : fs::directory_iterator(dir / "frames"))
        files.push_back("frames/" + e.path().filename().string());
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  for (const auto& f : files)
    if (fs::exists(a / f) != fs::exists(b / f) || read_file(a / f) != read_file(b / f))
      out.push_back(f);
  const Json sa = physics(Json::parse(read_file(a / "summary.json")));
  const Json sb = physics(Json::parse(read_file(b / "summary.json")));
  for (auto it = sa.begin(); it != sa.end(); ++it)
    if (!sb.contains(it.key()) || sb[it.key()] != it.value())
      out.push_back("summary.json " + it.key());
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v)
    s += x + "\n";
  return s;
}

class Checkpoint : public ::testing::Test {
protected:
  // blast_scene() in a folder of this test's, and its uninterrupted run there (outputs name the
  // scene file, so every run of the test reads this one).
  static const fs::path& scene() {
    static const fs::path file = testing::write_scene("scene", blast_scene());
    return file;
  }
  static const fs::path& reference() {
    static const fs::path out = [] {
      const fs::path dir = scene().parent_path() / "reference";
      const Ran r = run_fdemcl({"run", scene().string(), "--out", dir.string(), "--quiet"},
                               scene().parent_path() / "reference.txt");
      EXPECT_EQ(r.code, 0) << r.output;
      return dir;
    }();
    return out;
  }
  // An output folder of this test's, and the file its run's output goes to.
  static fs::path folder(const std::string& name) { return scene().parent_path() / name; }
};

// The fact: a run killed with SIGKILL at a random moment after a checkpoint, three times in a
// row, each time resumed with --resume from the newest checkpoint of its folder (the killed run
// may have written frames and begun a checkpoint after it), ends with bitwise the histories,
// fragments, frames and summary physics of the uninterrupted run.
TEST_F(Checkpoint, KilledThreeTimesAndResumedGivesTheUninterruptedRun) {
  const fs::path& ref = reference();
  const fs::path out = folder("killed"), log = folder("killed.txt");
  // kills up to one checkpoint spacing (of the uninterrupted run's wall time) after a checkpoint
  const Json ref_summary = Json::parse(read_file(ref / "summary.json"));
  const double spacing = ref_summary["wall_time"].get<double>() /
                         (ref_summary["checkpoint"]["written"].get<double>() + 1);
  std::random_device device;
  const unsigned seed = device();
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> delay(0, spacing);
  SCOPED_TRACE("seed " + std::to_string(seed));
  int resumed_from = 0;
  std::vector<long> killed_after; // the step of the newest checkpoint when each kill came
  for (int round = 0; round < 3; ++round) {
    std::vector<std::string> args{"run", scene().string(), "--quiet"};
    if (round == 0)
      args.insert(args.end(), {"--out", out.string()});
    else
      args.insert(args.end(), {"--resume", out.string()});
    Child child(args, log);
    ASSERT_TRUE(child.started());
    while (newest_sequence(working(out)) <= resumed_from) { // a checkpoint of this segment
      ASSERT_FALSE(child.ended()) << "round " << round << " ended before a checkpoint:\n"
                                  << read_file(log);
      std::this_thread::sleep_for(2ms);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(delay(random)));
    child.signal(SIGKILL);
    const int status = child.wait();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "round " << round << ": the run ended before it was killed:\n"
        << read_file(log);
    resumed_from = newest_sequence(working(out));
    killed_after.push_back(
        read_checkpoint_header(checkpoint_file(working(out), resumed_from)).step);
    EXPECT_FALSE(fs::exists(out)) << "a killed run's outputs stay in its working folder";
  }
  std::printf("killed after the checkpoints of steps %ld, %ld, %ld (of %ld)\n", killed_after[0],
              killed_after[1], killed_after[2],
              Json::parse(read_file(ref / "summary.json"))["steps"].get<long>());
  for (std::size_t i = 1; i < killed_after.size(); ++i)
    EXPECT_GT(killed_after[i], killed_after[i - 1]);
  const Ran last = run_fdemcl({"run", scene().string(), "--resume", out.string(), "--quiet"}, log);
  ASSERT_EQ(last.code, 0) << last.output;
  const auto differs = differences(ref, out);
  EXPECT_TRUE(differs.empty()) << "differ from the uninterrupted run:\n" << joined(differs);
  EXPECT_FALSE(fs::exists(working(out))) << "the completed run's outputs moved into place";
  const Json summary = Json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["checkpoint"]["continued_at_step"], killed_after.back());
}

// The fact: SIGINT and SIGTERM stop a run at its next status read with a checkpoint, the outputs
// so far and summary status "interrupted", exit code 1; --resume then finishes it bitwise as the
// uninterrupted run.
TEST_F(Checkpoint, InterruptWritesACheckpointAndTheResumeFinishesBitwise) {
  const fs::path& ref = reference();
  for (const int sig : {SIGINT, SIGTERM}) {
    const std::string name = sig == SIGINT ? "sigint" : "sigterm";
    SCOPED_TRACE(name);
    const fs::path out = folder(name), log = folder(name + ".txt");
    {
      Child child({"run", scene().string(), "--out", out.string(), "--quiet"}, log);
      ASSERT_TRUE(child.started());
      while (newest_sequence(working(out)) < 1) {
        ASSERT_FALSE(child.ended()) << read_file(log);
        std::this_thread::sleep_for(2ms);
      }
      child.signal(sig);
      const int status = child.wait();
      ASSERT_TRUE(WIFEXITED(status)) << read_file(log);
      EXPECT_EQ(WEXITSTATUS(status), 1) << read_file(log);
    }
    const std::string output = read_file(log);
    EXPECT_NE(output.find(sig == SIGINT ? "SIGINT" : "SIGTERM"), std::string::npos) << output;
    EXPECT_NE(output.find("--resume " + out.string()), std::string::npos) << output;
    // the outputs so far are in the run's working folder
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    const Json summary = Json::parse(read_file(working(out) / "summary.json"));
    EXPECT_EQ(summary["status"], "interrupted");
    const fs::path last = summary["checkpoint"]["last"].get<std::string>();
    EXPECT_EQ(last, checkpoint_file(working(out), newest_sequence(working(out))));
    // the outputs so far: histories up to the checkpoint's time
    const auto histories = testing::read_histories_csv(working(out) / "histories.csv");
    const CheckpointHeader header = read_checkpoint_header(last);
    ASSERT_FALSE(histories.at("time").empty());
    EXPECT_LE(histories.at("time").back(), header.time);
    EXPECT_EQ(summary["steps"], header.step);
    const Ran resumed = run_fdemcl({"run", scene().string(), "--resume", out.string(), "--quiet"},
                                   folder(name + "2.txt"));
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    const auto differs = differences(ref, out);
    EXPECT_TRUE(differs.empty()) << "differ from the uninterrupted run:\n" << joined(differs);
  }
}

// The fact: a continuation drops what the stopped run wrote after its checkpoint (frames, a newer
// checkpoint, and temporaries of writes it did not finish) and keeps what came before; a
// continuation of a completed run's checkpoint leaves that folder as it is until it completes;
// a fresh run drops every checkpoint of the folder's previous run; after a run only the newest
// two checkpoints are left.
TEST_F(Checkpoint, ContinuationDropsLaterFramesAndTheNewestTwoAreKept) {
  const fs::path& ref = reference();
  const int last = newest_sequence(ref);
  ASSERT_GE(last, 5); // 9 written
  const auto kept = list_checkpoints(ref);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].first, last - 1);
  // the working folder of a run that stopped after the newest checkpoint: the reference's
  // outputs, and what a run killed later than the older checkpoint may leave (frames after it,
  // the newer checkpoint, a temporary of a write that never finished: pid 999999999 is none)
  const fs::path dir = folder("copy"), work = working(dir);
  fs::remove_all(dir);
  fs::remove_all(work);
  fs::copy(ref, work, fs::copy_options::recursive);
  const CheckpointHeader older = read_checkpoint_header(checkpoint_file(work, last - 1));
  ASSERT_GT(older.frames, 0);
  std::ofstream(work / "frames" / "triangles_0099.vtu") << "stale";
  std::ofstream(work / ".histories.csv.tmp999999999") << "torn";
  const fs::path log = folder("copy.txt");
  {
    // a refused continuation (another scene) touches nothing
    const Ran r =
        run_fdemcl({"run", scene().string(), "--restart", checkpoint_file(work, last - 1).string(),
                    "--out", dir.string(), "--set", "run.end_time=5e-3"},
                   log);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(fs::exists(work / "frames" / "triangles_0099.vtu"));
    EXPECT_TRUE(fs::exists(checkpoint_file(work, last)));
    EXPECT_TRUE(fs::exists(work / "summary.json"));
  }
  // before its first step the continuation removes the newer checkpoint (the last thing the
  // folder's set-up removes), the frames after the older one and the temporary; it keeps the
  // frames before
  Child child({"run", scene().string(), "--restart", checkpoint_file(work, last - 1).string(),
               "--out", dir.string(), "--quiet"},
              log);
  ASSERT_TRUE(child.started());
  while (fs::exists(checkpoint_file(work, last)) && !child.ended())
    std::this_thread::sleep_for(1ms);
  EXPECT_FALSE(fs::exists(work / "summary.json"));
  EXPECT_FALSE(fs::exists(work / "frames" / "triangles_0099.vtu"));
  EXPECT_TRUE(fs::exists(work / fmt::format("frames/triangles_{:04d}.vtu", older.frames - 1)));
  EXPECT_FALSE(fs::exists(work / ".histories.csv.tmp999999999"));
  ASSERT_TRUE(WIFEXITED(child.wait()));
  EXPECT_TRUE(differences(ref, dir).empty()) << joined(differences(ref, dir));
  EXPECT_FALSE(fs::exists(work));
  EXPECT_EQ(list_checkpoints(dir).size(), 2u);
  // a continuation of the completed run's older checkpoint gets the same outputs again, its
  // frames and checkpoints before it taken from the completed folder
  const Ran again =
      run_fdemcl({"run", scene().string(), "--restart", checkpoint_file(dir, last - 1).string(),
                  "--out", dir.string(), "--quiet"},
                 log);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_TRUE(differences(ref, dir).empty()) << joined(differences(ref, dir));
  // a fresh run into the folder leaves none of the old run's checkpoints
  const fs::path fresh_scene = testing::write_scene("fresh", small_scene());
  const Ran fresh = run_fdemcl({"run", fresh_scene.string(), "--out", dir.string(), "--set",
                                "output.checkpoint_interval=0", "--quiet"},
                               log);
  ASSERT_EQ(fresh.code, 0) << fresh.output;
  EXPECT_TRUE(list_checkpoints(dir).empty());
}

// The fact: writing checkpoints changes no result: with output.checkpoint_every_s small enough
// for a checkpoint at every status read, the outputs are bitwise those of a run without any, and
// the newest two checkpoints are left.
TEST(CheckpointClock, CheckpointsAtEveryStatusReadChangeNothing) {
  const fs::path scene = testing::write_scene("scene", small_scene());
  const fs::path dir = scene.parent_path();
  const Ran none = run_fdemcl({"run", scene.string(), "--out", (dir / "none").string(), "--set",
                               "output.checkpoint_interval=0", "--quiet"},
                              dir / "none.txt");
  ASSERT_EQ(none.code, 0) << none.output;
  EXPECT_TRUE(list_checkpoints(dir / "none").empty());
  const Ran every = run_fdemcl({"run", scene.string(), "--out", (dir / "every").string(), "--set",
                                "output.checkpoint_interval=0", "--set",
                                "output.checkpoint_every_s=1e-9", "--quiet"},
                               dir / "every.txt");
  ASSERT_EQ(every.code, 0) << every.output;
  const Json summary = Json::parse(read_file(dir / "every" / "summary.json"));
  const long steps = summary["steps"].get<long>();
  // a status read every 10 steps (run.status_interval), all but the last one's
  EXPECT_EQ(summary["checkpoint"]["written"].get<long>(), (steps - 1) / 10 + 1);
  const auto kept = list_checkpoints(dir / "every");
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[1].first, summary["checkpoint"]["written"].get<long>());
  const auto differs = differences(dir / "none", dir / "every");
  EXPECT_TRUE(differs.empty()) << joined(differs);
}

// Damping, cohesive softening on every interior edge, an incoming wave through a viscous
// boundary, a prescribed base velocity, a traction and ramped gravity: the state of the phases
// the blast scene leaves out.
std::string phases_scene() {
  return R"([run]
name = "checkpoint_phases"
end_time = 1.5e-3
precision = "double"
status_interval = 20
[mesh]
file = ")" FDEMCL_SOURCE_DIR R"(/tests/data/square.geo"
size = 0.2
[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
damping = 0.05
fracture = "cohesive"
tensile_strength = 1.0e6
cohesion = 2.0e6
friction_angle = 30.0
GI = 20.0
GII = 100.0
[[boundary]]
curve = "bottom"
type = "velocity"
vy = { shape = "half_sine", frequency = 2000.0, amplitude = 2.0 }
[[boundary]]
curve = "left"
type = "viscous"
wave = { kind = "S", shape = "half_sine", frequency = 3000.0, amplitude = 0.5 }
[[boundary]]
curve = "top"
type = "traction"
tx = { shape = "ramp", value = 1.0e5, duration = 5.0e-4 }
[gravity]
g = [0.0, -9.81]
ramp = 1.0e-3
[[monitor]]
name = "M"
point = [0.5, 0.5]
[output]
history_interval = 2.0e-5
frame_interval = 3.0e-4
checkpoint_interval = 4.0e-4
)";
}

// The fact: continued from its older kept checkpoint, a run with damping, cohesive joints,
// dashpots with an incoming wave, prescribed velocities, tractions and gravity ends bitwise as
// the uninterrupted run.
// Runs `text` to its end, then again from the older of its two kept checkpoints in a copy of
// the folder, and checks that the continuation's outputs are bitwise the uninterrupted run's.
void expect_continuation_bitwise(const std::string& text) {
  const fs::path scene = testing::write_scene("scene", text);
  const fs::path dir = scene.parent_path(), ref = dir / "reference", again = dir / "again";
  const Ran r =
      run_fdemcl({"run", scene.string(), "--out", ref.string(), "--quiet"}, dir / "reference.txt");
  ASSERT_EQ(r.code, 0) << r.output;
  const Json summary = Json::parse(read_file(ref / "summary.json"));
  ASSERT_GT(summary["fractures"]["total"].get<long>(), 0) << "nothing broke: a weak test";
  fs::copy(ref, again, fs::copy_options::recursive);
  const auto kept = list_checkpoints(again);
  ASSERT_EQ(kept.size(), 2u);
  const Ran c = run_fdemcl({"run", scene.string(), "--restart", kept[0].second.string(), "--out",
                            again.string(), "--quiet"},
                           dir / "again.txt");
  ASSERT_EQ(c.code, 0) << c.output;
  const auto differs = differences(ref, again);
  EXPECT_TRUE(differs.empty()) << joined(differs);
}

TEST(CheckpointPhases, DampingCohesiveWavesAndLoadsContinueBitwise) {
  expect_continuation_bitwise(phases_scene());
}

// The fact: with the overlapped chamber refresh (borehole.refresh_overlap) the blast continued
// from its older kept checkpoint ends bitwise as the uninterrupted run, and the checkpoint holds
// the refresh in flight, whose chambers take effect at the next refresh. (The histories alone
// would not tell a checkpoint without it: the continuation's first refresh interval happens to
// see no crack join the chamber.)
TEST(CheckpointPhases, OverlappedChamberRefreshContinuesBitwise) {
  std::string text = blast_scene();
  const std::string interval = "refresh_interval = 4\n";
  text.replace(text.find(interval), interval.size(), interval + "refresh_overlap = true\n");
  // to 1.2 ms: the continuation starts at 0.4 ms, while the rock cracks around the chamber
  const std::string end = "end_time = 4.0e-3";
  text.replace(text.find(end), end.size(), "end_time = 1.2e-3");
  expect_continuation_bitwise(text);
  // what the continuation started from: the refresh in flight and the chambers it found
  const auto kept = list_checkpoints(testing::test_folder("scene") / "again");
  ASSERT_FALSE(kept.empty());
  const h5::File h5 = open_checkpoint(kept[0].second);
  EXPECT_EQ(h5.read_vector<int>("gas/refresh_pending"), std::vector<int>{1});
  EXPECT_TRUE(h5.has("gas/blast_next/face_chamber"));
}

class CheckpointRefusal : public ::testing::Test {
protected:
  void SetUp() override {
    scene_ = testing::write_scene("scene", small_scene());
    out_ = scene_.parent_path() / "out";
    const Ran r = run_fdemcl({"run", scene_.string(), "--out", out_.string(), "--quiet"}, log());
    ASSERT_EQ(r.code, 0) << r.output;
    ASSERT_FALSE(list_checkpoints(out_).empty());
    checkpoint_ = list_checkpoints(out_).back().second;
  }
  fs::path log() const { return scene_.parent_path() / "log.txt"; }
  // A continuation into a folder of its own (the run's stays as it is).
  Ran restart(std::vector<std::string> extra, const fs::path& from) {
    std::vector<std::string> args{"run",       scene_.string(),
                                  "--restart", from.string(),
                                  "--out",     (scene_.parent_path() / "again").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_fdemcl(args, log());
  }
  void expect_refused(const Ran& r, const fs::path& file, const std::string& why) {
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(scene_.parent_path() / "again" / "summary.json"));
  }
  fs::path scene_, out_, checkpoint_;
};

// The fact: a checkpoint continues only the scene that wrote it; a changed setting is named with
// both values.
TEST_F(CheckpointRefusal, AnotherSceneIsRefusedNamingTheSetting) {
  expect_refused(restart({"--set", "material.0.young=21e9"}, checkpoint_), checkpoint_,
                 "material.0.young (20000000000 in the checkpoint, 21000000000 now)");
  // where the outputs go and when checkpoints come are no part of the identity
  const Ran ok = restart({"--set", "output.checkpoint_interval=0", "--quiet"}, checkpoint_);
  EXPECT_EQ(ok.code, 0) << ok.output;
}

// The fact: a checkpoint written in double does not continue in float.
TEST_F(CheckpointRefusal, AnotherPrecisionIsRefused) {
  expect_refused(restart({"--precision", "float"}, checkpoint_), checkpoint_,
                 "its precision is double, this run's is float");
}

// The fact: a checkpoint written by another version of fdemcl is refused (the header is read
// and checked before any state).
TEST_F(CheckpointRefusal, AnotherVersionIsRefused) {
  CheckpointHeader header = read_checkpoint_header(checkpoint_);
  header.identity.version = "0.0.9 (git 0123456789ab)";
  header.sequence = 77;
  const fs::path other = scene_.parent_path() / "other";
  write_checkpoint(other, header, [](CheckpointIO&) {});
  const fs::path file = checkpoint_file(other, 77);
  expect_refused(restart({}, file), file, "written by fdemcl 0.0.9 (git 0123456789ab)");
}

// The fact: a --restart path that is no checkpoint, and --resume of a folder without any, are
// bad input naming the path.
TEST_F(CheckpointRefusal, BadPathsAreRefusedNamingThem) {
  const fs::path missing = scene_.parent_path() / "no_such.h5";
  expect_refused(restart({}, missing), missing, "no such checkpoint file");
  expect_refused(restart({}, out_ / "histories.h5"), out_ / "histories.h5",
                 "not an fdemcl checkpoint");
  expect_refused(restart({}, out_ / "histories.csv"), out_ / "histories.csv", "not an HDF5 file");
  const fs::path empty = scene_.parent_path() / "empty";
  fs::create_directories(empty);
  const Ran r = run_fdemcl({"run", scene_.string(), "--resume", empty.string()}, log());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(empty.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no checkpoint"), std::string::npos) << r.output;
  const Ran both = run_fdemcl(
      {"run", scene_.string(), "--resume", out_.string(), "--restart", checkpoint_.string()},
      log());
  EXPECT_EQ(both.code, 2) << both.output;
}

// The fact: the identity check names every difference at once, and a change of device only
// warns (the run is correct, its round-off may differ).
TEST(CheckpointIdentity, DifferencesAreNamedAndTheDeviceOnlyWarns) {
  RunIdentity then;
  then.version = "0.1.0 (git a)";
  then.kernels = "k";
  then.precision = "double";
  then.settings = {{"run.end_time", "0.1"}, {"joint.0.kn", "5e8"}};
  then.model = "m";
  then.dt = 1e-6;
  then.device = "cpu";
  then.work_group = 64;
  RunIdentity now = then;
  EXPECT_TRUE(check_identity("c.h5", then, now).empty());
  now.device = "gpu";
  const auto warnings = check_identity("c.h5", then, now);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("written on cpu, continued on gpu"), std::string::npos);
  now.precision = "float";
  now.settings = {{"run.end_time", "0.2"}, {"joint.0.ks", "5e8"}};
  try {
    check_identity("c.h5", then, now);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("c.h5: cannot continue"), std::string::npos) << m;
    EXPECT_NE(m.find("precision is double, this run's is float"), std::string::npos) << m;
    EXPECT_NE(m.find("run.end_time (0.1 in the checkpoint, 0.2 now)"), std::string::npos) << m;
    EXPECT_NE(m.find("joint.0.kn (5e8 in the checkpoint, not set now)"), std::string::npos) << m;
    EXPECT_NE(m.find("joint.0.ks (not set in the checkpoint, 5e8 now)"), std::string::npos) << m;
  }
}

// The fact: the identity is the scene after --set, less where the outputs go, when checkpoints
// come, and the device and precision (compared as what the run uses).
TEST(CheckpointIdentity, SettingsAreTheSceneAfterOverridesLessOutputsAndCheckpoints) {
  const fs::path file = testing::write_scene("scene", small_scene());
  const Scene scene = load_scene(file, {"material.0.young=21e9", "output.dir=elsewhere",
                                        "run.device=cpu", "output.checkpoint_every_s=60"});
  const SceneValues values = identity_settings(scene);
  const auto value = [&](const std::string& key) {
    for (const auto& [k, v] : values)
      if (k == key) return v;
    return std::string("(absent)");
  };
  EXPECT_EQ(value("material.0.young"), "21000000000");
  EXPECT_EQ(value("run.status_interval"), "10");
  EXPECT_EQ(value("run.name"), "\"checkpoint_small\"");
  for (const char* key : {"output.dir", "run.device", "run.precision", "output.checkpoint_every_s",
                          "output.checkpoint_interval"})
    EXPECT_EQ(value(key), "(absent)") << key;
}

// The fact: a checkpoint stores floats, doubles, integers, the status block and pairs exactly
// (a float through its double and back is itself, -0 and denormals included) and reads back the
// header it was written with.
TEST(CheckpointIdentity, ValuesRoundTripExactly) {
  const fs::path dir = testing::test_folder("roundtrip");
  fs::remove_all(dir);
  std::vector<float> floats{0.1f, -0.0f, 1e-42f, 3.4e38f};
  std::vector<double> doubles{0.1, -0.0, 5e-324, 1.7976931348623157e308};
  std::vector<std::array<int, 2>> pairs{{1, 2}, {-3, 2147483647}};
  std::vector<StatusBlock> status(1);
  status[0].inverted_triangle = FDEM_NONE;
  status[0].fractures_total = 12;
  long step = 123456789012L;
  CheckpointHeader header;
  header.identity.version = "v";
  header.identity.settings = {{"a.b", "1"}, {"c", "\"x y\""}};
  header.sequence = 3;
  header.step = 42;
  header.frames = 5;
  const WrittenCheckpoint written = write_checkpoint(dir, header, [&](CheckpointIO& io) {
    CheckpointIO g = io.group("g");
    g.values("floats", floats);
    g.values("doubles", doubles);
    g.values("pairs", pairs);
    g.values("status", status);
    g.value("step", step);
  });
  EXPECT_EQ(written.file, checkpoint_file(dir, 3));
  EXPECT_GT(written.bytes, 0u);
  const CheckpointHeader read = read_checkpoint_header(written.file);
  EXPECT_EQ(read.identity.version, "v");
  EXPECT_EQ(read.identity.settings, header.identity.settings);
  EXPECT_EQ(read.step, 42);
  EXPECT_EQ(read.frames, 5);
  const h5::File h5 = open_checkpoint(written.file);
  CheckpointIO io = CheckpointIO::loading(h5);
  CheckpointIO g = io.group("g");
  std::vector<float> f2;
  std::vector<double> d2;
  std::vector<std::array<int, 2>> p2;
  std::vector<StatusBlock> s2;
  long step2 = 0;
  g.values("floats", f2);
  g.values("doubles", d2);
  g.values("pairs", p2);
  g.values("status", s2);
  g.value("step", step2);
  ASSERT_EQ(f2.size(), floats.size());
  EXPECT_EQ(std::memcmp(f2.data(), floats.data(), sizeof(float) * floats.size()), 0);
  ASSERT_EQ(d2.size(), doubles.size());
  EXPECT_EQ(std::memcmp(d2.data(), doubles.data(), sizeof(double) * doubles.size()), 0);
  EXPECT_EQ(p2, pairs);
  ASSERT_EQ(s2.size(), 1u);
  EXPECT_EQ(std::memcmp(&s2[0], &status[0], sizeof(StatusBlock)), 0);
  EXPECT_EQ(step2, step);
  // a dataset that is missing is bad input naming the file and the dataset
  std::vector<double> none;
  try {
    g.values("missing", none);
    ADD_FAILURE() << "read a missing dataset";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(written.file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/g/missing"), std::string::npos) << e.what();
  }
}

} // namespace
} // namespace fdemcl
