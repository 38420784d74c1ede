// Sweeps on Dask distributed (issue 15 item 4, docs/sweeps.md): tools/sweep.py expands a sweep
// file into fdemcl runs on a LocalCluster of two workers. A 2 x 2 grid of the CLI tests' bar
// (wave amplitude x Young's modulus) runs every member once: each monitor's peak particle
// velocity is the wave's amplitude and the stiff rock takes twice the steps, the table's swept
// columns are the expansion, and a second invocation runs nothing and leaves every byte as it
// was. A member made unstable by a forced dt is reported failed with its exit code and
// message, is not rerun without --retry, and --retry after the fix runs it alone. A sweep file
// that cannot work is refused with exit 2, naming the file and the key.
#include "child_process.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fdemcl::testing::edit;
using fdemcl::testing::folder_contents;
using fdemcl::testing::Ran;
using fdemcl::testing::read_file;
using fdemcl::testing::run_program;
using fdemcl::testing::write_file;

const std::string python = "/usr/bin/python3";
const std::string sweep_py = std::string(FDEMCL_SOURCE_DIR) + "/tools/sweep.py";

// The CLI tests' bar (40 triangles, viscous ends) with a 200 Hz, 1 m/s P-wave half sine: 60
// steps to 6 ms at 20 GPa, the peak passing the monitor at 10 m by then.
std::string bar_scene(const std::string& dt) {
  const std::string bar = edit(fdemcl::testing::small_bar_scene("bar"), "end_time = 1e-3\n",
                               "end_time = 6e-3\ndt = " + dt + "\n");
  return edit(bar, "frequency = 1000.0", "frequency = 200.0");
}

// One CSV file as rows of column -> text (RFC 4180 quoting: the device string has commas).
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& file) {
  const std::string text = read_file(file);
  std::vector<std::vector<std::string>> records(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      records.back().push_back(cell);
      cell.clear();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      records.back().push_back(cell);
      cell.clear();
      records.emplace_back();
    } else {
      cell += c;
    }
  }
  if (!cell.empty() || !records.back().empty()) records.back().push_back(cell);
  if (records.back().empty()) records.pop_back();
  std::vector<std::map<std::string, std::string>> rows;
  if (records.empty()) return rows;
  for (std::size_t r = 1; r < records.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < records[0].size() && c < records[r].size(); ++c)
      row[records[0][c]] = records[r][c];
    rows.push_back(row);
  }
  return rows;
}

std::string status_of(const fs::path& summary) {
  const std::string s = read_file(summary);
  const auto at = s.find("\"status\": \"");
  if (at == std::string::npos) return "";
  const auto from = at + 11;
  return s.substr(from, s.find('"', from) - from);
}

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1))
    ++n;
  return n;
}

class SweepTest : public fdemcl::testing::TempFolderTest {
protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    const Ran probe = run_program(python, {"-c", "import distributed, tomllib"}, dir / "probe.log");
    if (probe.code != 0)
      GTEST_SKIP() << "python3-distributed is not importable by " << python
                   << " (tools/setup.sh installs it): " << probe.output;
    fs::copy_file(fs::path(FDEMCL_SOURCE_DIR) / "cases/bar_wave/bar.geo", dir / "bar.geo");
    write_file(dir / "scene.toml", bar_scene("\"auto\""));
  }

  // Runs tools/sweep.py on `sweep` (a file in the test's folder) with `extra` options, on a
  // LocalCluster of two workers.
  Ran sweep(const std::string& file, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{sweep_py,   (dir / file).string(), "--out",     root().string(),
                                  "--fdemcl", FDEMCL_BINARY,         "--workers", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto start = std::chrono::steady_clock::now();
    Ran r = run_program(python, args, dir / "sweep.log");
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }

  fs::path root() const { return dir / "out"; }
  fs::path member(const std::string& name) const { return root() / "members" / name; }

  double seconds = 0;
};

const std::string grid_sweep = R"([sweep]
scene = "scene.toml"
out = "out"
short_names = { "boundary.0.wave.amplitude" = "amplitude", "material.0.young" = "E" }

[grid]
"boundary.0.wave.amplitude" = [1.0, 2.0]
"material.0.young" = [20.008e9, 80.032e9]
)";

TEST_F(SweepTest, GridRunsEveryMemberOnceAndTabulatesIt) {
  write_file(dir / "grid.toml", grid_sweep);
  const Ran first = sweep("grid.toml");
  ASSERT_EQ(first.code, 0) << first.output;
  RecordProperty("first_sweep_seconds", std::to_string(seconds));

  // the expansion: last key fastest, names from the short names and the values
  const std::vector<std::string> names{
      "m000_amplitude=1_E=2.0008e+10", "m001_amplitude=1_E=8.0032e+10",
      "m002_amplitude=2_E=2.0008e+10", "m003_amplitude=2_E=8.0032e+10"};
  for (const auto& name : names) {
    EXPECT_EQ(status_of(member(name) / "summary.json"), "completed") << name;
    EXPECT_TRUE(fs::exists(member(name).string() + ".log")) << name;
  }
  const auto rows = read_csv(root() / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u) << read_file(root() / "sweep.csv");
  std::map<std::string, double> ppv, steps;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    EXPECT_EQ(row.at("member"), names[i]);
    EXPECT_EQ(row.at("status"), "completed");
    EXPECT_EQ(row.at("exit_code"), "0");
    EXPECT_GT(std::stod(row.at("member_wall_s")), 0.0);
    EXPECT_EQ(row.at("boundary.0.wave.amplitude"), i < 2 ? "1.0" : "2.0");
    EXPECT_EQ(row.at("material.0.young"), i % 2 == 0 ? "20008000000.0" : "80032000000.0");
    ppv[names[i]] = std::stod(row.at("monitors/A/peak_particle_velocity"));
    steps[names[i]] = std::stod(row.at("steps"));
    // a P wave of particle velocity a passes the monitor at a (bar_wave: +0.16 % at h = 0.5 m;
    // this bar's h = 1 m has three elements per half wavelength at 80 GPa)
    const double amplitude = i < 2 ? 1.0 : 2.0;
    EXPECT_NEAR(ppv[names[i]] / amplitude, 1.0, 0.06) << names[i];
  }
  // twice the amplitude, twice the peak, but for the finite-strain triangles' departure from
  // linearity, of the order of the strain v/Cp (3.3e-4 per m/s at 20 GPa; 2.6e-4 measured);
  // four times E, twice Cp, half the stable step
  EXPECT_NEAR(ppv[names[2]] / ppv[names[0]], 2.0, 2e-3);
  EXPECT_NEAR(ppv[names[3]] / ppv[names[1]], 2.0, 2e-3);
  EXPECT_EQ(steps[names[0]], 60.0);
  EXPECT_EQ(steps[names[1]], 120.0);
  const std::string meta = read_file(root() / "sweep_meta.json");
  for (const auto& name : names)
    EXPECT_NE(meta.find("\"" + name + "\""), std::string::npos) << name;
  EXPECT_NE(meta.find("\"material.0.young=80032000000.0\""), std::string::npos) << meta;

  // a second invocation runs nothing: every member's files and the table byte for byte
  const auto before = folder_contents(root());
  const Ran again = sweep("grid.toml", {"--plot", "monitors/A/peak_particle_velocity", "steps"});
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("4 finished, 0 to run"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("engine:"), std::string::npos) << "no cluster started";
  auto after = folder_contents(root());
  ASSERT_TRUE(after.count("sweep.png")) << again.output;
  EXPECT_EQ(after["sweep.png"].substr(1, 3), "PNG");
  EXPECT_GT(after["sweep.png"].size(), 10000u);
  after.erase("sweep.png");
  after.erase("sweep_meta.json"); // its "updated" date; the members' records below
  auto before_meta = before;
  before_meta.erase("sweep_meta.json");
  EXPECT_TRUE(after == before_meta) << "a finished member or the table changed";
  const std::string meta_again = read_file(root() / "sweep_meta.json");
  EXPECT_EQ(count(meta_again, "\"started\":"), 4u) << "one attempt per member";
}

TEST_F(SweepTest, FailedMemberIsReportedAndRerunAloneWithRetry) {
  // a forced dt of 1e-4 s is stable up to 60 GPa here and inverts a triangle at 80 GPa
  write_file(dir / "scene.toml", bar_scene("1.0e-4"));
  write_file(dir / "stiffness.toml", R"([sweep]
scene = "scene.toml"
out = "out"
force_dt = true

[grid]
"material.0.young" = [20.008e9, 40.016e9, 60.024e9, 80.032e9]
)");
  const Ran first = sweep("stiffness.toml");
  ASSERT_EQ(first.code, 1) << first.output;
  const std::string bad = "m003_young=8.0032e+10";
  const std::vector<std::string> good{"m000_young=2.0008e+10", "m001_young=4.0016e+10",
                                      "m002_young=6.0024e+10"};
  EXPECT_NE(first.output.find("1 member(s) failed:\n  " + bad + ": unstable, exit code 1"),
            std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("inverted (J <= 0)"), std::string::npos)
      << "the last lines of the member's stderr: " << first.output;
  for (const auto& name : good)
    EXPECT_EQ(status_of(member(name) / "summary.json"), "completed") << name;
  EXPECT_FALSE(fs::exists(member(bad) / "summary.json"));
  EXPECT_EQ(status_of(member(bad).string() + ".partial/summary.json"), "unstable");
  auto rows = read_csv(root() / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3].at("status"), "unstable");
  EXPECT_EQ(rows[3].at("exit_code"), "1");
  EXPECT_NE(rows[3].at("error").find("inverted"), std::string::npos) << rows[3].at("error");
  EXPECT_EQ(rows[3].at("steps"), "50"); // the partial summary's figures: where it stopped

  // without --retry the failed member stays failed, nothing runs
  const auto before = folder_contents(root() / "members");
  const Ran held = sweep("stiffness.toml");
  EXPECT_EQ(held.code, 1) << held.output;
  EXPECT_NE(held.output.find("3 finished, 0 to run, 1 failed before and held"), std::string::npos)
      << held.output;
  EXPECT_TRUE(folder_contents(root() / "members") == before) << "a member ran again";

  // the cause fixed (the stable step), --retry runs the failed member alone
  write_file(dir / "scene.toml", bar_scene("\"auto\""));
  const Ran retried = sweep("stiffness.toml", {"--retry"});
  ASSERT_EQ(retried.code, 0) << retried.output;
  EXPECT_NE(retried.output.find("1 to run (1 of them failed before: --retry)"), std::string::npos)
      << retried.output;
  EXPECT_NE(retried.output.find("[1/1] " + bad + ": completed"), std::string::npos)
      << retried.output;
  EXPECT_EQ(status_of(member(bad) / "summary.json"), "completed");
  const auto after = folder_contents(root() / "members");
  for (const auto& name : good) {
    for (const auto& [file, bytes] : before) {
      if (file.rfind(name, 0) == 0) {
        EXPECT_TRUE(after.count(file) && after.at(file) == bytes) << file << " changed";
      }
    }
  }
  EXPECT_EQ(count(read_file(member(bad).string() + ".log"), "== sweep: attempt started"), 2u);
  rows = read_csv(root() / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows)
    EXPECT_EQ(row.at("status"), "completed") << row.at("member");
  EXPECT_EQ(rows[3].at("steps"), "120"); // its own stable step now
}

TEST_F(SweepTest, BadSweepFilesAreRefusedNamingTheKey) {
  const std::string head = "[sweep]\nscene = \"scene.toml\"\nout = \"out\"\n";
  const std::vector<std::pair<std::string, std::string>> cases{
      {head + "[grid]\n\"run.end_time\" = 1e-3\n",
       "grid.run.end_time: expected a non-empty list of values"},
      {edit(head, "scene.toml", "missing.toml") + "[grid]\n\"run.end_time\" = [1e-3]\n",
       "sweep.scene: no scene file"},
      {head + "colour = 1\n[grid]\n\"a.b\" = [1]\n", "sweep.colour: unknown key"},
      {head, "expected a [grid]"},
      {head + "[grid]\n\"a.b\" = [1]\n[[member]]\n\"a.b\" = 2\n", "member: expected either a grid"},
      {head + "[grid]\n\"a.b\" = [1, 1]\n", "grid.a.b: expected distinct values"},
      {head + "[grid]\n\"a.b\" = []\n", "grid.a.b: expected a non-empty list"},
      {head + "[[member]]\nname = \"a/b\"\n\"a.b\" = 1\n", "member.0.name: expected a folder"},
      {head + "set = { \"a.b\" = 1 }\n[grid]\n\"a.b\" = [1, 2]\n",
       "a.b: swept and also fixed in sweep.set"},
      {head + "[grid\n", "not valid TOML"},
  };
  for (const auto& [text, message] : cases) {
    write_file(dir / "bad.toml", text);
    const Ran r = sweep("bad.toml");
    EXPECT_EQ(r.code, 2) << text << r.output;
    EXPECT_NE(r.output.find("sweep.py: error: " + (dir / "bad.toml").string() + ": " + message),
              std::string::npos)
        << text << r.output;
    EXPECT_FALSE(fs::exists(root())) << "nothing written for " << text;
  }
}

} // namespace
