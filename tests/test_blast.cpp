// Validation of the blasting part (SPEC 7): the equation of state and the merge rule of
// chambers (fdemcl::chamber_pressure and the Blast class, no device), and small blast scenes run
// in-process: the recorded pressure follows the adiabat of the recorded chamber area, the
// chamber grows and the rock fractures with the energy balanced, the exact area method's
// pressure curve is smoother than the approx one, a delayed hole starts at its own detonation
// time, and halving the refresh interval does not change the results materially.
#include "blast.hpp"
#include "diagnostics.hpp"
#include "kernels/fdem_shared.h"
#include "model.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace fdemcl;

namespace {

using Columns = std::map<std::string, std::vector<double>>;

struct SceneRun {
  Columns c;
  bool completed = false;
  std::string message;
  double dt = 0; // the run's time step (histories.csv header)
  Scene scene;
  Json summary; // what summary.json holds
};

// Writes `toml` to a temp dir, runs it in-process and reads its histories.csv.
SceneRun run_scene_text(const std::string& name, const std::string& toml,
                        bool separate_kernels = false) {
  const auto file = fdemcl::testing::write_scene("blast_" + name, toml);
  const auto out = file.parent_path() / "out";
  const Scene scene = load_scene(file);
  const RunResult r = fdemcl::testing::run_quietly(scene, out, separate_kernels);
  // r.out_dir: `out`, or its working folder for a run that did not complete
  SceneRun run{fdemcl::testing::read_histories_csv(r.out_dir / "histories.csv"),
               r.completed,
               r.message,
               0,
               scene,
               r.summary};
  std::ifstream in(r.out_dir / "histories.csv");
  for (std::string line; std::getline(in, line) && line.rfind('#', 0) == 0;)
    if (line.rfind("# dt: ", 0) == 0) run.dt = std::strtod(line.c_str() + 6, nullptr);
  return run;
}

// Runs shared between tests (each is run once per process).
const SceneRun& cached_run(const std::string& name, const std::string& toml) {
  static std::map<std::string, SceneRun> runs;
  auto it = runs.find(name);
  if (it == runs.end()) it = runs.emplace(name, run_scene_text(name, toml)).first;
  return it->second;
}

constexpr double p0 = 0.2e9, gamma_gas = 1.4, r0 = 0.05, vp = 200.0;

struct Settings {
  std::string area = "exact"; // chamber_area
  int refresh = 10;           // refresh_interval
  bool overlap = false;       // refresh_overlap
  bool in_cracks = true;      // gas_in_cracks
  std::string dt = "\"auto\"";
  double history = 2.0e-5;
  int status = 50; // status_interval (the default)
  double end_time = 2.0e-3;
};

std::string number(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.17g", v);
  return s;
}

// The throw_blast rock (a hard granite, every interior edge a linear joint), soft contact and
// viscous far boundaries; the free face (curve "top") is free.
std::string rock_and_boundaries(const Settings& s, const std::string& geo) {
  return "[run]\nname = \"blast\"\nend_time = " + number(s.end_time) + "\ndt = " + s.dt +
         "\nprecision = \"double\"\nstatus_interval = " + std::to_string(s.status) + "\n" +
         fdemcl::testing::small_blast_rock(geo) +
         "[output]\nhistory_interval = " + number(s.history) + "\nframe_interval = 0.0\n";
}

std::string borehole(const Settings& s, const std::string& curve, double x, double t_d,
                     double peak) {
  return "[[borehole]]\ncurve = \"" + curve + "\"\ncenter = [" + number(x) +
         ", 0.0]\nradius = 0.05\ndetonation_time = " + number(t_d) +
         "\npeak_pressure = " + number(peak) +
         "\ngamma = 1.4\ngas = true\ngas_velocity = 200.0\nchamber_area = \"" + s.area +
         "\"\nrefresh_interval = " + std::to_string(s.refresh) +
         "\nrefresh_overlap = " + (s.overlap ? "true" : "false") +
         "\ngas_in_cracks = " + (s.in_cracks ? "true" : "false") + "\n";
}

// tests/data/blast_small.geo: 3 m x 3 m, one hole of radius 0.05 at the origin, free face 1 m
// above it; 1401 triangles graded from 0.08 m at the wall to 0.15 m.
std::string small_scene(const Settings& s) {
  return rock_and_boundaries(s, "blast_small.geo") + borehole(s, "hole", 0.0, 0.0, p0);
}

// tests/data/blast_two_holes.geo: holes at (-0.5, 0) (t_d = 0) and (0.5, 0) (t_d = 2 ms).
std::string two_hole_scene(const Settings& s, double peak1 = p0) {
  return rock_and_boundaries(s, "blast_two_holes.geo") + borehole(s, "hole0", -0.5, 0.0, p0) +
         borehole(s, "hole1", 0.5, 2.0e-3, peak1);
}

double relative(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// Fluctuation of a sampled curve: sum |P[i+1] - 2 P[i] + P[i-1]| / sum |P[i]|.
double second_difference_measure(const std::vector<double>& p) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    den += std::abs(p[i]);
    if (i > 0 && i + 1 < p.size()) num += std::abs(p[i + 1] - 2 * p[i] + p[i - 1]);
  }
  return den > 0 ? num / den : 0;
}

// Sign changes of dP per sample interval.
double sign_change_rate(const std::vector<double>& p) {
  int changes = 0;
  double last = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double d = p[i] - p[i - 1];
    if (d == 0) continue;
    if (last != 0 && (d > 0) != (last > 0)) ++changes;
    last = d;
  }
  return p.size() > 2 ? double(changes) / double(p.size() - 2) : 0;
}

} // namespace

// SPEC 7 EOS: for one hole the merged-chamber formula is the adiabat P0 r (V0 / V)^gamma, to
// round-off (1e-14), for any rise fraction r, expansion and gamma.
TEST(BlastUnit, ChamberPressureOfOneHoleIsTheAdiabat) {
  const double v0 = 0.00707;
  for (double g : {1.4, 1.25, 3.0})
    for (double r : {1.0, 0.5, 0.01})
      for (double v : {v0, 1.7 * v0, 12.0 * v0, 0.5 * v0}) {
        const double expected = p0 * r * std::pow(v0 / v, g);
        EXPECT_LT(relative(chamber_pressure({p0 * r}, {v0}, v, g), expected), 1e-14)
            << "gamma " << g << " r " << r << " V/V0 " << v / v0;
      }
  EXPECT_LT(relative(chamber_pressure({p0}, {v0}, v0, 1.4), p0), 1e-14); // P = P0 at the start
}

// SPEC 7 merged chambers: each gas keeps its amount, sum_i (P0_i r_i)^(1/gamma) V0_i =
// P^(1/gamma) V (1e-12); two equal gases in their own combined area keep their pressure; a hole
// whose pressure has not risen yet (r = 0) adds no gas.
TEST(BlastUnit, MergedChambersConserveTheGasAmount) {
  const double g = 1.4;
  const std::vector<double> p0r{2.0e8, 0.3 * 5.0e7}, v0{0.00707, 0.0031};
  for (double v : {0.00707 + 0.0031, 0.05, 0.9}) {
    const double p = chamber_pressure(p0r, v0, v, g);
    const double before = std::pow(p0r[0], 1 / g) * v0[0] + std::pow(p0r[1], 1 / g) * v0[1];
    EXPECT_LT(relative(std::pow(p, 1 / g) * v, before), 1e-12) << "V " << v;
    EXPECT_GT(p, 0);
  }
  EXPECT_LT(relative(chamber_pressure({p0, p0}, {0.007, 0.003}, 0.01, g), p0), 1e-12);
  EXPECT_LT(relative(chamber_pressure({p0, 0.0}, {0.007, 0.003}, 0.02, g),
                     chamber_pressure({p0}, {0.007}, 0.02, g)),
            1e-14);
}

// One hole, 0.2 GPa of gas driving into the cracks it reaches (refresh every 10 steps): the
// recorded pressure is P0 (V0 / V)^gamma of the recorded area at every sample (1e-9, V0 the
// area at detonation, the first sample), the chamber grows, the rock fractures, and the energy
// balance error stays within 1% of the work put in. The recorded chamber state is the one at
// the sample's time (samples are read back every 50 steps, the default status_interval): its
// gas front radius lies between R0 + vp (t - refresh_interval dt) and R0 + vp t.
TEST(Blast, PressureFollowsTheAdiabatOfTheGrowingChamber) {
  const SceneRun& run = cached_run("small_exact", small_scene({}));
  ASSERT_TRUE(run.completed) << run.message;
  const Columns& c = run.c;
  const auto& t = c.at("time");
  const auto& p = c.at("borehole_0_pressure");
  const auto& v = c.at("borehole_0_area");
  const auto& front = c.at("borehole_0_front_radius");
  ASSERT_GT(t.size(), 50u);
  ASSERT_EQ(t[0], 0.0);
  const double v0 = v[0];
  const Model model = build_model(run.scene);
  EXPECT_LT(relative(v0, ChamberGeometry(model).hole_area(0)), 1e-12); // the hole at detonation
  ASSERT_GT(run.dt, 0);
  const double lag = 10 * run.dt; // the front radius of the last refresh, every 10 steps
  int bad_eos = 0, bad_front = 0, bad_balance = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double expected = p0 * std::pow(v0 / v[i], gamma_gas);
    if (!(relative(p[i], expected) < 1e-9)) {
      if (++bad_eos <= 5) ADD_FAILURE() << "t " << t[i] << ": P " << p[i] << ", EOS " << expected;
    }
    const double ahead = r0 + vp * t[i], behind = r0 + vp * std::max(0.0, t[i] - lag);
    if (front[i] > ahead + 1e-12 || front[i] < behind - 1e-12) {
      if (++bad_front <= 5)
        ADD_FAILURE() << "t " << t[i] << ": front radius " << front[i] << " outside [" << behind
                      << ", " << ahead << "]: the sample holds the chamber of another time";
    }
    const double input = c.at("energy_gas_work")[i] + c.at("energy_external_work")[i];
    if (std::abs(c.at("energy_balance_error")[i]) > 0.01 * std::abs(input) + 1e-9) {
      if (++bad_balance <= 5)
        ADD_FAILURE() << "t " << t[i] << ": balance error " << c.at("energy_balance_error")[i]
                      << " J of " << input << " J put in";
    }
  }
  EXPECT_EQ(bad_eos, 0);
  EXPECT_EQ(bad_front, 0);
  EXPECT_EQ(bad_balance, 0);
  const double v_max = *std::max_element(v.begin(), v.end());
  std::printf("V0 %.6g m2, V(end) %.6g m2, max %.6g m2, P(end) %.6g Pa, fractures %g, gas work "
              "%.6g J/m, balance error %.6g J/m\n",
              v0, v.back(), v_max, p.back(), c.at("fracture_total").back(),
              c.at("energy_gas_work").back(), c.at("energy_balance_error").back());
  EXPECT_GT(v.back(), 2 * v0); // the chamber grew
  EXPECT_LT(p.back(), 0.5 * p0);
  EXPECT_GT(c.at("fracture_total").back(), 0);
  EXPECT_GT(c.at("energy_gas_work").back(), 0);
}

// SPEC 7 / the issue: the exact area method's pressure curve fluctuates less than the approx
// one. Sampled at every refresh (dt = 2.5 us, a sample and a status read every 10 steps), the
// fluctuation sum |P[i+1] - 2 P[i] + P[i-1]| / sum |P| of the exact method is the smaller. (On
// this mesh, wall triangles larger than the hole, the approx area collapses as soon as the front
// passes the wall vertices and its run goes unstable; the measure is taken over the samples it
// recorded.)
// summary.json times every phase the blast plan runs (SPEC 5's step: joints, contact, gas,
// boundary loads, element forces and node update; and the host's broad phase, chamber refresh
// and sampling), each share non-negative, the shares summing to 1.
TEST(Blast, SummaryTimesEveryPhaseOfTheStep) {
  const SceneRun& run = cached_run("small_exact", small_scene({}));
  ASSERT_TRUE(run.completed) << run.message;
  const Json& shares = run.summary.at("phase_time_share");
  double total = 0;
  for (const char* phase :
       {"joints", "contact", "gas", "boundary loads", "element forces and node update",
        "contact broad phase", "gas chamber refresh", "sampling"}) {
    ASSERT_TRUE(shares.contains(phase)) << phase << " missing from " << shares.dump();
    EXPECT_GE(shares.at(phase).get<double>(), 0.0) << phase;
    EXPECT_GT(run.summary.at("phase_seconds").at(phase).at("device").get<double>() +
                  run.summary.at("phase_seconds").at(phase).at("host").get<double>(),
              0.0)
        << phase << " took no time";
  }
  for (const auto& [phase, share] : shares.items())
    total += share.get<double>();
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_FALSE(shares.contains("waiting for the device")) << "waits are the device's time again";
  // a sample's own kernels (monitors, the contact's and gas's work) are timed too
  EXPECT_GT(run.summary.at("phase_seconds").at("sampling").at("device").get<double>(), 0.0);
}

TEST(Blast, ExactAreaPressureFluctuatesLessThanApprox) {
  Settings s;
  s.dt = "2.5e-6";
  s.history = 2.5e-5;
  s.status = 10;
  const SceneRun exact = run_scene_text("exact_refresh_samples", small_scene(s));
  s.area = "approx";
  const SceneRun approx = run_scene_text("approx_refresh_samples", small_scene(s));
  ASSERT_TRUE(exact.completed) << exact.message;
  const auto& pe = exact.c.at("borehole_0_pressure");
  const auto& pa = approx.c.at("borehole_0_pressure");
  const double fe = second_difference_measure(pe), fa = second_difference_measure(pa);
  std::printf("exact:  %zu samples, fluctuation %.6g, dP sign changes per sample %.4g, "
              "completed %d\n",
              pe.size(), fe, sign_change_rate(pe), int(exact.completed));
  std::printf("approx: %zu samples, fluctuation %.6g, dP sign changes per sample %.4g, "
              "completed %d %s\n",
              pa.size(), fa, sign_change_rate(pa), int(approx.completed), approx.message.c_str());
  ASSERT_GE(pa.size(), 3u);
  EXPECT_LT(fe, fa);
}

// SPEC 7 delays: hole 1, detonated 2 ms after hole 0, carries no pressure before 2 ms and its
// own P0 at the first sample at or after its detonation (its chamber is then its own hole,
// V = V0), while hole 0's gas has already expanded (below half its P0). A sample every 10 steps
// of dt = 2.5 us (read back every 50, the default status_interval) and the gas refreshed every
// step, so the first sample at or after 2 ms holds hole 1's chamber at its detonation (with
// refresh_interval 10 this two-hole run goes unstable at 1.4 ms: see
// RefreshIntervalHalvedChangesLittle).
TEST(Blast, DelayedHoleStartsAtItsDetonationTime) {
  Settings s;
  s.dt = "2.5e-6";
  s.history = 2.5e-5;
  s.refresh = 1;
  s.end_time = 2.3e-3;
  const SceneRun run = run_scene_text("two_holes_delay", two_hole_scene(s));
  ASSERT_TRUE(run.completed) << run.message;
  const Columns& c = run.c;
  const auto& t = c.at("time");
  const auto& p1 = c.at("borehole_1_pressure");
  const auto& p0c = c.at("borehole_0_pressure");
  std::size_t first = t.size();
  int early = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 2.0e-3) {
      if (p1[i] != 0.0 && ++early <= 5)
        ADD_FAILURE() << "t " << t[i] << " before hole 1's detonation: P1 = " << p1[i];
    } else if (first == t.size()) {
      first = i;
    }
  }
  EXPECT_EQ(early, 0);
  ASSERT_LT(first, t.size());
  std::printf("first sample at or after 2 ms: t %.9g s, P1 %.9g Pa, P0 %.9g Pa, V1 %.6g m2\n",
              t[first], p1[first], p0c[first], c.at("borehole_1_area")[first]);
  EXPECT_LT(relative(p1[first], p0), 1e-12);
  EXPECT_GT(p0c[first], 0);
  EXPECT_LT(p0c[first], 0.5 * p0);
  // hole 0 decays: its pressure at 2 ms is below its earlier samples' maximum after 0.1 ms
  double before = 0;
  for (std::size_t i = 0; i < first; ++i)
    if (t[i] >= 1.0e-4) before = std::max(before, p0c[i]);
  EXPECT_LT(p0c[first], before);
  // after its detonation hole 1's gas expands too
  EXPECT_LT(p1.back(), p1[first]);
}

namespace {

struct TwoHoles {
  Scene scene;
  Model model;
  std::vector<int> bridge; // the joints along y = 0 between the holes
};

TwoHoles two_hole_model(double peak1) {
  const auto dir = std::filesystem::temp_directory_path() / "fdemcl_blast_two_hole_model";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.toml") << two_hole_scene({}, peak1);
  TwoHoles h{load_scene(dir / "scene.toml"), {}, {}};
  h.model = build_model(h.scene);
  for (std::size_t j = 0; j < h.model.joints.size(); ++j) {
    bool on = true;
    for (int n : h.model.joints[j].nodes) {
      const auto& x = h.model.X[n];
      on = on && std::abs(x[1]) < 1e-9 && std::abs(x[0]) <= 0.5 - r0 + 1e-9;
    }
    if (on) h.bridge.push_back(static_cast<int>(j));
  }
  return h;
}

std::vector<std::array<double, 2>> scaled(const Model& m, double s) {
  std::vector<std::array<double, 2>> x(m.X);
  for (auto& p : x)
    p = {s * p[0], s * p[1]};
  return x;
}

} // namespace

// SPEC 7 merged chambers through the Blast class (no device): with the bridge of joints between
// the two holes intact they are separate chambers at P0_i and V0_i (each hole's own area); once
// the bridge is broken and both fronts cover it, both holes report one chamber, one area (the
// exact area of both holes and the bridge) and one pressure
// [sum_i P0_i^(1/gamma) V0_i / V]^gamma, and every hole-wall and bridge face loads it. Hole 1 has
// half hole 0's P0, so the merged pressure is neither; the rock is dilated by 10% before the
// merge, so V is 1.21 (V0_0 + V0_1). A hole not yet detonated joins no chamber.
TEST(BlastUnit, MergedChambersShareOnePressure) {
  const double p0_1 = 0.1e9;
  const TwoHoles h = two_hole_model(p0_1);
  const Model& m = h.model;
  ASSERT_GE(h.bridge.size(), 5u);
  const ChamberGeometry geometry(m);
  const double a0 = geometry.hole_area(0), a1 = geometry.hole_area(1);
  EXPECT_LT(relative(a0, 2 * std::sqrt(2.0) * r0 * r0), 1e-9); // an 8-gon of circumradius R0
  EXPECT_LT(relative(a1, a0), 1e-9);
  std::vector<int> intact(m.joints.size(), 0), broken = intact;
  for (int j : h.bridge)
    broken[j] = JOINT_BROKEN;
  int hole_edges = 0;
  for (const auto& w : m.holes)
    hole_edges += static_cast<int>(w.edges.size());
  const double t = 1.0e-2; // fronts 2.05 m and 1.65 m: the whole bridge
  const double expected_merged = std::pow(
      (std::pow(p0, 1 / gamma_gas) * a0 + std::pow(p0_1, 1 / gamma_gas) * a1) / (1.21 * (a0 + a1)),
      gamma_gas);

  { // intact, then broken with the rock dilated
    Blast blast(h.scene, m);
    blast.refresh(t, m.X, intact);
    const auto& s = blast.holes();
    ASSERT_EQ(s.size(), 2u);
    EXPECT_NE(s[0].chamber, s[1].chamber);
    EXPECT_GE(s[0].chamber, 0);
    EXPECT_GE(s[1].chamber, 0);
    EXPECT_LT(relative(s[0].pressure, p0), 1e-12);
    EXPECT_LT(relative(s[1].pressure, p0_1), 1e-12);
    EXPECT_LT(relative(s[0].initial_area, a0), 1e-12);
    EXPECT_LT(relative(s[1].initial_area, a1), 1e-12);
    EXPECT_LT(relative(s[0].area, a0), 1e-12);
    EXPECT_EQ(s[0].cracks, 0);

    const auto x = scaled(m, 1.1);
    blast.refresh(t, x, broken);
    ASSERT_GE(s[0].chamber, 0);
    EXPECT_EQ(s[0].chamber, s[1].chamber);
    EXPECT_EQ(blast.chamber_pressure().size(), 1u);
    EXPECT_EQ(s[0].pressure, s[1].pressure);
    EXPECT_EQ(s[0].area, s[1].area);
    EXPECT_EQ(s[0].cracks, static_cast<int>(h.bridge.size()));
    const double v = geometry.exact_area(geometry.faces({0, 1}, h.bridge), h.bridge, x);
    EXPECT_LT(relative(s[0].area, v), 1e-12);
    EXPECT_LT(relative(v, 1.21 * (a0 + a1)), 1e-9);
    EXPECT_LT(relative(s[0].pressure, chamber_pressure({p0, p0_1}, {a0, a1}, v, gamma_gas)), 1e-12);
    EXPECT_LT(relative(s[0].pressure, expected_merged), 1e-9);
    std::printf("merged: P %.9g Pa (P0 %.3g, %.3g), V %.9g m2 (V0 %.6g + %.6g)\n", s[0].pressure,
                p0, p0_1, s[0].area, a0, a1);
    int loaded = 0;
    for (int k : blast.face_chamber()) {
      EXPECT_TRUE(k == -1 || k == s[0].chamber);
      loaded += k == s[0].chamber;
    }
    EXPECT_EQ(loaded, hole_edges + 2 * static_cast<int>(h.bridge.size()));
  }

  { // merged at detonation: each hole's V0 is its own area
    Blast blast(h.scene, m);
    blast.refresh(t, m.X, broken);
    const auto& s = blast.holes();
    EXPECT_EQ(s[0].chamber, s[1].chamber);
    EXPECT_LT(relative(s[0].initial_area, a0), 1e-12);
    EXPECT_LT(relative(s[1].initial_area, a1), 1e-12);
    EXPECT_LT(relative(s[0].area, a0 + a1), 1e-12);
    EXPECT_LT(relative(s[1].pressure, chamber_pressure({p0, p0_1}, {a0, a1}, a0 + a1, gamma_gas)),
              1e-12);
  }

  { // hole 1 not detonated yet (t_d = 2 ms): hole 0's chamber takes the bridge alone
    Blast blast(h.scene, m);
    blast.refresh(1.0e-3, m.X, broken);
    const auto& s = blast.holes();
    EXPECT_GE(s[0].chamber, 0);
    EXPECT_EQ(s[1].chamber, -1);
    EXPECT_FALSE(s[1].detonated);
    EXPECT_EQ(s[1].pressure, 0.0);
    EXPECT_LT(relative(s[0].pressure, p0), 1e-12); // the closed bridge adds no area
    EXPECT_GT(s[0].cracks, 0);
    EXPECT_LT(s[0].cracks, static_cast<int>(h.bridge.size())); // front 0.25 m: part of it
  }
}

// gas_in_cracks = false (issue 13's no-crack variant): the same broken bridge and dilated rock
// that merge the two chambers above leave each hole its own chamber, the hole alone: no crack,
// the hole's area (1.21 V0_i), its own adiabat P0_i (V0_i / V)^gamma, and only the hole walls
// loaded.
TEST(BlastUnit, GasInTheHoleAloneEntersNoCrack) {
  TwoHoles h = two_hole_model(0.1e9);
  for (auto& b : h.scene.boreholes)
    b.gas_in_cracks = false;
  const Model& m = h.model;
  const ChamberGeometry geometry(m);
  std::vector<int> broken(m.joints.size(), 0);
  for (int j : h.bridge)
    broken[j] = JOINT_BROKEN;
  Blast blast(h.scene, m);
  blast.refresh(1.0e-2, m.X, broken); // detonation: V0 the holes' own areas
  blast.refresh(1.0e-2, scaled(m, 1.1), broken);
  const auto& s = blast.holes();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NE(s[0].chamber, s[1].chamber);
  int hole_edges = 0;
  for (int i = 0; i < 2; ++i) {
    const double a = geometry.hole_area(i), p = i == 0 ? p0 : 0.1e9;
    ASSERT_GE(s[i].chamber, 0);
    EXPECT_EQ(s[i].cracks, 0);
    EXPECT_LT(relative(s[i].initial_area, a), 1e-12);
    EXPECT_LT(relative(s[i].area, 1.21 * a), 1e-9);
    EXPECT_LT(relative(s[i].pressure, p * std::pow(1 / 1.21, gamma_gas)), 1e-9);
    hole_edges += static_cast<int>(m.holes[i].edges.size());
  }
  int loaded = 0;
  for (int k : blast.face_chamber())
    loaded += k >= 0;
  EXPECT_EQ(loaded, hole_edges);
}

// SPEC 7: halving the refresh interval must not change the results materially. The one-hole
// run with refresh_interval 10 and 5: the gas work and the kinetic energy at 2 ms agree within
// 10%, and neither exceeds what the adiabatic gas can give, P0 V0 / (gamma - 1).
TEST(Blast, RefreshIntervalHalvedChangesLittle) {
  const SceneRun& ten = cached_run("small_exact", small_scene({}));
  Settings s;
  s.refresh = 5;
  const SceneRun& five = cached_run("small_exact_refresh5", small_scene(s));
  ASSERT_TRUE(ten.completed) << ten.message;
  ASSERT_TRUE(five.completed) << five.message;
  const double v0 = ten.c.at("borehole_0_area")[0];
  const double bound = p0 * v0 / (gamma_gas - 1);
  const double w10 = ten.c.at("energy_gas_work").back(), w5 = five.c.at("energy_gas_work").back();
  const double k10 = ten.c.at("energy_kinetic").back(), k5 = five.c.at("energy_kinetic").back();
  const auto peak = [](const SceneRun& r) {
    const auto& s = r.c.at("max_speed");
    return *std::max_element(s.begin(), s.end());
  };
  std::printf("refresh 10: gas work %.6g J/m, kinetic %.6g J/m, peak speed %.4g m/s\n"
              "refresh  5: gas work %.6g J/m, kinetic %.6g J/m, peak speed %.4g m/s\n"
              "adiabatic limit P0 V0 / (gamma - 1) = %.6g J/m\n",
              w10, k10, peak(ten), w5, k5, peak(five), bound);
  EXPECT_LT(relative(w10, w5), 0.1);
  EXPECT_LT(relative(k10, k5), 0.1);
  EXPECT_LE(w10, bound);
  EXPECT_LE(w5, bound);
}

// Every history of `b` is bitwise that of `a`, sample by sample.
void expect_bitwise_same(const SceneRun& a, const SceneRun& b, const std::string& what) {
  ASSERT_EQ(a.c.size(), b.c.size()) << what;
  for (const auto& [column, values] : a.c) {
    const auto& other = b.c.at(column);
    ASSERT_EQ(values.size(), other.size()) << what << ": " << column;
    for (std::size_t i = 0; i < values.size(); ++i)
      ASSERT_EQ(std::memcmp(&values[i], &other[i], sizeof(double)), 0)
          << what << ": " << column << " sample " << i << ": " << values[i] << " vs " << other[i];
  }
}

// The overlapped refresh (borehole.refresh_overlap) finds the chambers on a host thread from
// the positions and joint flags read at the refresh before: only the chambers' topology lags, by
// one refresh. A hole whose gas enters no crack has a topology that never changes, so the run is
// bitwise the blocking one: same pressures, areas, fronts and everything they drive.
TEST(Blast, OverlappedRefreshOfAChamberThatNeverChangesIsTheBlockingRun) {
  Settings s;
  s.in_cracks = false;
  s.refresh = 5;
  s.end_time = 1.0e-3;
  const SceneRun blocking = run_scene_text("hole_only_blocking", small_scene(s));
  s.overlap = true;
  const SceneRun overlapped = run_scene_text("hole_only_overlapped", small_scene(s));
  ASSERT_TRUE(blocking.completed) << blocking.message;
  ASSERT_TRUE(overlapped.completed) << overlapped.message;
  EXPECT_GT(blocking.c.at("fracture_total").back(), 0); // the rock cracks around the hole
  expect_bitwise_same(blocking, overlapped, "hole only");
}

// With gas in the cracks the lag of one refresh delays by refresh_interval steps when a crack's
// faces take the pressure. At refresh_interval 4 (that of the gas cases) the one-hole run,
// overlapped and blocking, ends at 2 ms with the fracture count, the chamber pressure and the
// gas work within 1 % (issue 15).
TEST(Blast, OverlappedRefreshKeepsFracturesAndPressureWithinOnePercent) {
  Settings s;
  s.refresh = 4;
  const SceneRun blocking = run_scene_text("small_exact_refresh4", small_scene(s));
  s.overlap = true;
  const SceneRun overlapped = run_scene_text("small_exact_overlapped", small_scene(s));
  ASSERT_TRUE(blocking.completed) << blocking.message;
  ASSERT_TRUE(overlapped.completed) << overlapped.message;
  for (const char* column : {"fracture_total", "borehole_0_pressure", "energy_gas_work",
                             "energy_kinetic", "borehole_0_area"}) {
    const double b = blocking.c.at(column).back(), o = overlapped.c.at(column).back();
    std::printf("%-20s at 2 ms: blocking %.6g, overlapped %.6g (%+.2f %%)\n", column, b, o,
                100 * (o - b) / b);
  }
  for (const char* column : {"fracture_total", "borehole_0_pressure", "energy_gas_work"})
    EXPECT_LT(relative(overlapped.c.at(column).back(), blocking.c.at(column).back()), 0.01)
        << column;
  // Reported, not held to 1 %: the pressure's impulse, sum P dt over the samples. The cracks
  // join the chamber a refresh later, which keeps it smaller and its pressure higher for
  // longer (+1.3 % at interval 4, +0.4 % at 2 on this machine); compared sample by sample the
  // curves differ by tens of percent where the joining jumps come at other steps.
  const auto impulse = [](const SceneRun& r) {
    const auto& t = r.c.at("time");
    const auto& p = r.c.at("borehole_0_pressure");
    double sum = 0;
    for (std::size_t i = 1; i < t.size(); ++i)
      sum += 0.5 * (p[i] + p[i - 1]) * (t[i] - t[i - 1]);
    return sum;
  };
  std::printf("pressure impulse: blocking %.6g, overlapped %.6g Pa s\n", impulse(blocking),
              impulse(overlapped));
}

// The fused update of a fully discrete mesh (discrete.cl: each triangle advances its own
// nodes) computes the same sums in the same order as compute_triangle_forces + integrate_nodes,
// and the joints' and boundary edges' forces in one launch (forces.cl) are those of their own
// kernels: the blast scene (joints breaking, contact, gas, viscous boundaries), and the same
// scene with gravity and a geostatic initial stress, give bitwise the same histories with both
// fusions and with neither (--separate-kernels).
void expect_same_histories_both_ways(const std::string& name, const std::string& scene) {
  const auto file = fdemcl::testing::write_scene("blast_" + name + "_plan", scene);
  const FeaturePlan fused_plan = prepare_run(load_scene(file), false)->plan;
  const FeaturePlan separate_plan = prepare_run(load_scene(file), false, false)->plan;
  EXPECT_TRUE(fused_plan.discrete);
  EXPECT_TRUE(fused_plan.fused_joints && fused_plan.fused_edges && !fused_plan.fused_triangles);
  EXPECT_FALSE(separate_plan.discrete);
  EXPECT_FALSE(separate_plan.fused_forces());
  const SceneRun& fused = cached_run(name, scene);
  const SceneRun separate = run_scene_text(name + "_separate", scene, true);
  ASSERT_TRUE(fused.completed) << fused.message;
  ASSERT_TRUE(separate.completed) << separate.message;
  EXPECT_GT(fused.c.at("fracture_total").back(), 0); // the fracture and contact paths ran
  expect_bitwise_same(fused, separate, name);
}

TEST(FusedUpdate, SameHistoriesAsSeparateKernels) {
  expect_same_histories_both_ways("small_exact", small_scene({}));
}

TEST(FusedUpdate, SameHistoriesWithGravityAndInitialStress) {
  Settings s;
  s.end_time = 1.0e-3;
  const std::string scene = small_scene(s) +
                            "[gravity]\ng = [0.0, -9.81]\n[initial_stress]\ntype = "
                            "\"geostatic\"\nsurface_y = 1.0\nk0 = 0.5\n";
  expect_same_histories_both_ways("small_loaded", scene);
}

// On a mesh whose triangles share nodes the triangles' corner forces join the joints' and the
// boundary edges' in the one launch (compute_forces_fused) on the steps without sums: the P
// wave across a joint (cases/pwave_joint: 2 joints, viscous ends, the whole-model sums every
// 1 ms, so most steps take the fused launch) to 60 ms gives bitwise the same histories as with
// every kernel on its own.
TEST(FusedForces, TrianglesJointsAndEdgesInOneLaunchGiveTheSeparateKernelsHistories) {
  const std::vector<std::string> overrides{"run.end_time=0.06", "output.energy_interval=1e-3"};
  const Scene scene = load_scene(FDEMCL_SOURCE_DIR "/cases/pwave_joint/scene.toml", overrides);
  const auto setup = prepare_run(scene, false);
  EXPECT_FALSE(setup->plan.discrete);
  EXPECT_TRUE(setup->plan.fused_joints && setup->plan.fused_edges && setup->plan.fused_triangles);
  const std::vector<std::string> expected{"compute_forces_fused", "integrate_nodes"};
  EXPECT_EQ(setup->plan.fused_step_kernels, expected);
  SceneRun runs[2];
  for (bool separate : {false, true}) {
    const RunResult r = fdemcl::testing::run_quietly(
        scene,
        std::filesystem::temp_directory_path() /
            (separate ? "fdemcl_fused_forces_separate" : "fdemcl_fused_forces"),
        separate);
    ASSERT_TRUE(r.completed) << r.message;
    runs[separate].c = fdemcl::testing::read_histories_csv(r.out_dir / "histories.csv");
  }
  EXPECT_GT(runs[0].c.at("monitor_B_vx").size(), 1000u);
  expect_bitwise_same(runs[0], runs[1], "pwave_joint");
}

// With damping the triangle kernel adds each step's dissipated work (over the interval that
// ends at step k, from v_{k-1/2}), which the history sample of step k reads before the node
// update: fused into the update, every sample would hold it one step late (measured on this
// scene to 1 ms: energy/damping 649 against 720 J/m at the first sample, 3875.4 against 3877.1
// at the end), so a damped discrete mesh keeps the separate kernels.
TEST(FusedUpdate, DampingKeepsTheSeparateKernels) {
  std::string scene = small_scene({});
  const std::string material = "poisson = 0.25\nfracture";
  ASSERT_NE(scene.find(material), std::string::npos);
  scene.replace(scene.find(material), material.size(), "poisson = 0.25\ndamping = 0.1\nfracture");
  const auto file = fdemcl::testing::write_scene("blast_damped_plan", scene);
  const auto setup = prepare_run(load_scene(file), false);
  EXPECT_TRUE(setup->model.every_node_in_one_triangle());
  EXPECT_TRUE(setup->plan.damping);
  EXPECT_FALSE(setup->plan.discrete);
}

// output.energy_interval takes the whole-model sums (energies, momentum, largest speed, broken
// lengths) less often and changes nothing else: the one-hole blast (joints breaking, contact,
// gas, viscous boundaries) sampled every 20 us, its sums every 0.2 ms. Every other series
// (monitors, fracture counts, chamber, overlap) is bitwise that of the run with the sums at
// every sample; the sums' series equal that run's where they were due (the first sample at or
// after each 0.2 ms, and the last) and hold that value at the samples between.
TEST(Sampling, EnergyIntervalSumsLessOftenAndChangesNothingElse) {
  const std::string scene = small_scene({});
  const SceneRun& every_sample = cached_run("small_exact", scene);
  const SceneRun sparse =
      run_scene_text("small_energy_interval",
                     fdemcl::testing::edit(scene, "frame_interval = 0.0\n",
                                           "frame_interval = 0.0\nenergy_interval = 2.0e-4\n"));
  ASSERT_TRUE(every_sample.completed) << every_sample.message;
  ASSERT_TRUE(sparse.completed) << sparse.message;
  const auto is_sum = [](const std::string& c) {
    return c.starts_with("energy_") || c.starts_with("momentum_") || c == "max_speed" ||
           c.ends_with("length");
  };
  const Columns& a = every_sample.c;
  const Columns& b = sparse.c;
  ASSERT_EQ(a.size(), b.size());
  std::size_t sums = 0;
  for (const auto& [column, values] : a) {
    ASSERT_EQ(values.size(), b.at(column).size()) << column;
    if (!is_sum(column)) {
      EXPECT_EQ(values, b.at(column)) << column;
      continue;
    }
    ++sums;
    const auto& t = a.at("time");
    std::size_t measured = 0;
    double next = 0, held = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= next - 1e-12 || i + 1 == t.size()) {
        held = values[i];
        next = (std::floor(t[i] / 2.0e-4 + 1e-9) + 1) * 2.0e-4;
        ++measured;
      }
      ASSERT_EQ(b.at(column)[i], held) << column << " at t = " << t[i];
    }
    EXPECT_EQ(measured, 11u) << column; // t = 0, 0.2, ..., 2 ms of 101 samples
  }
  EXPECT_EQ(sums, 9u + 1 + 3 + 3 + 1) << "energy (9, contact), momentum (3), lengths (3), speed";
  EXPECT_GT(a.at("fracture_length").back(), 0) << "the test needs cracks to open";
}

// The sampling rings hold the samples that can fall between two status reads, not a row per
// step: with a sample every 20 us and dt a tenth of that, 50 steps between status reads hold
// at most 5 samples, + one for the last step, one for rounding and the status row; with a
// sample every step, a row per step as before. The run with the tight rings takes every sample
// (101 over 2 ms).
TEST(Sampling, RingsHoldTheSamplesBetweenStatusReadsNotTheSteps) {
  Settings s;
  const auto file = fdemcl::testing::write_scene("blast_ring_rows", small_scene(s));
  const Scene scene = load_scene(file);
  EXPECT_EQ(fdemcl::sample_ring_rows(scene, 2.0e-6), 5 + 2 + 2);
  EXPECT_EQ(fdemcl::sample_ring_rows(scene, 4.0e-5), 50 + 2); // a sample every step
  EXPECT_EQ(fdemcl::sample_ring_rows(scene, 2.0e-5), 50 + 2);
  const SceneRun& run = cached_run("small_exact", small_scene({}));
  ASSERT_TRUE(run.completed) << run.message;
  EXPECT_EQ(run.c.at("time").size(), 101u);
  const int rows = fdemcl::sample_ring_rows(run.scene, run.dt);
  EXPECT_LT(rows, 50 + 2) << "dt " << run.dt << " s samples every few steps";
}
