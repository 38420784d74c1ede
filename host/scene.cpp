// The scene model: builds and validates the Scene from the TOML tables (DESIGN.md "Scene
// file"). Every value is checked here, once, so later stages can trust the Scene; the typed
// reads and their messages are toml_reader's, the --set edits scene_overrides'.
#include "scene.hpp"

#include "scene_keys.hpp"
#include "scene_overrides.hpp"
#include "toml_reader.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;
using namespace scene_tables;
using namespace toml_reader;

namespace {

// ---------------------------------------------------------------------------------------------
// Histories and waves (SPEC 6).

std::vector<std::array<double, 2>> read_table(const Reader& r, std::string_view k) {
  const toml::node* n = r.find(k);
  auto a = n->as_array();
  if (!a || a->empty())
    r.fail(k, fmt::format("expected a non-empty array of [time, value] pairs, got {}",
                          a ? "an empty array" : describe(*n)));
  std::vector<std::array<double, 2>> table;
  for (std::size_t i = 0; i < a->size(); ++i) {
    std::string key = fmt::format("{}.{}", r.key(k), i);
    auto p = a->get(i)->as_array();
    if (!p || p->size() != 2)
      input_error(r.file(), key,
                  fmt::format("expected a [time, value] pair, got {}",
                              p ? fmt::format("an array of {}", p->size()) : describe(*a->get(i))));
    double t = number_at(r.file(), key + ".0", *p->get(0), any_number);
    double v = number_at(r.file(), key + ".1", *p->get(1), any_number);
    // Interpolation needs a function of time: equal or falling times leave it undefined.
    if (!table.empty() && t <= table.back()[0])
      input_error(r.file(), key,
                  fmt::format("times must be strictly increasing, got {} after {}", number_text(t),
                              number_text(table.back()[0])));
    table.push_back({t, v});
  }
  return table;
}

// A history written as a table; `extra` is a key the caller reads itself (a wave's kind).
History history_table(const Reader& r, std::string_view extra = {}) {
  auto allow = [&](Keys keys) {
    if (!extra.empty()) keys.push_back(extra);
    r.only(keys);
  };
  History h;
  if (r.has("table")) {
    r.not_with("shape", "a table history takes no shape: give table = [[t, v], ...] alone");
    allow(table_history_keys);
    h.shape = History::Shape::table;
    h.table = read_table(r, "table");
    return h;
  }
  if (!r.has("shape"))
    r.fail("shape",
           missing + " (give shape = \"half_sine\" or \"ramp\", or table = [[t, v], ...])");
  h.shape = r.choice<History::Shape>(
      "shape", {{"half_sine", History::Shape::half_sine}, {"ramp", History::Shape::ramp}}, {});
  if (h.shape == History::Shape::half_sine) {
    allow(half_sine_keys);
    h.frequency = r.number("frequency", positive);
    h.amplitude = r.number("amplitude");
  } else {
    allow(ramp_keys);
    h.value = r.number("value");
    h.duration = r.number("duration", non_negative);
  }
  h.start = r.number_or("start", 0.0);
  return h;
}

// HISTORY: a number (constant) or a history table.
History history_at(const Reader& r, std::string_view k) {
  const toml::node* n = r.find(k);
  if (n->is_number()) {
    History h;
    h.value = number_at(r.file(), r.key(k), *n, any_number);
    return h;
  }
  if (!n->is_table())
    r.fail(k,
           fmt::format("expected a number or a history table ({{ shape = \"half_sine\" | \"ramp\", "
                       "... }} or {{ table = [[t, v], ...] }}), got {}",
                       describe(*n)));
  return history_table(*r.table(k));
}

std::optional<History> optional_history(const Reader& r, std::string_view k) {
  if (!r.has(k)) return std::nullopt;
  return history_at(r, k);
}

Wave read_wave(const Reader& r) {
  Wave w;
  w.kind = r.choice<WaveKind>(wave_kind_key, {{"P", WaveKind::P}, {"S", WaveKind::S}}, WaveKind::P);
  w.velocity = history_table(r, wave_kind_key);
  return w;
}

// ---------------------------------------------------------------------------------------------
// Sections.

const std::vector<std::pair<std::string_view, int>> fix_options = {
    {"x", fix_x}, {"y", fix_y}, {"xy", fix_xy}};

std::string_view model_name(FractureModel m) {
  switch (m) {
  case FractureModel::none:
    return "none";
  case FractureModel::cohesive:
    return "cohesive";
  case FractureModel::linear:
    return "linear";
  }
  return "?";
}

// Joint parameters of a [[material]] (selector "fracture") or a [[joint]] (selector "model").
JointParams read_joint_params(const Reader& r, FractureModel model, std::string_view selector) {
  auto only_with = [&](std::string_view needs) {
    return fmt::format("only used with {} = {}, this one has {} = \"{}\"", selector, needs,
                       selector, model_name(model));
  };
  if (model != FractureModel::linear)
    for (auto k : {"kn", "ks", "residual_friction_angle", "max_closure", "max_closure_strain"})
      r.not_with(k, only_with("\"linear\""));
  if (model != FractureModel::cohesive)
    for (auto k : {"GI", "GII", "penalty"})
      r.not_with(k, only_with("\"cohesive\""));
  JointParams p;
  p.model = model;
  if (model == FractureModel::none) {
    for (auto k : {"tensile_strength", "cohesion", "friction_angle"})
      r.not_with(k, only_with("\"cohesive\" or \"linear\""));
    return p;
  }
  if (model == FractureModel::linear) { // SPEC 3.1
    p.kn = r.number("kn", positive);
    p.ks = r.number("ks", positive);
    p.tensile_strength = r.number_or("tensile_strength", 0.0, strength);
    p.cohesion = r.number_or("cohesion", 0.0, strength);
    p.friction_angle = r.number_or("friction_angle", 0.0, angle);
    p.residual_friction_angle = r.number_or("residual_friction_angle", p.friction_angle, angle);
    p.max_closure = r.number_or("max_closure", 0.0, non_negative);
    p.max_closure_strain = r.number_or("max_closure_strain", 0.0, Range{0.0, 1.0, true, false});
    if (r.has("max_closure") && r.has("max_closure_strain"))
      r.fail("max_closure_strain", "expected one of max_closure (m) and max_closure_strain (a "
                                   "fraction of the joint's length), not both");
  } else { // SPEC 3.2: o_t = GI / (I_z ft) and s_t = GII / (I_z fs) divide by both strengths
    p.tensile_strength = r.number("tensile_strength", positive);
    p.cohesion = r.number("cohesion", positive);
    p.friction_angle = r.number_or("friction_angle", 0.0, angle);
    p.residual_friction_angle = p.friction_angle;
    p.GI = r.number("GI", positive);
    p.GII = r.number("GII", positive);
    p.penalty = r.number_or_auto("penalty", positive);
  }
  return p;
}

RunSettings read_run(const Reader& r) {
  r.only(run_keys);
  RunSettings s;
  s.name = r.string("name");
  // The name becomes the default output folder results/<name>: one folder, not a path.
  if (s.name.find('/') != std::string::npos)
    r.fail("name", fmt::format("expected a name without '/', got \"{}\"", s.name));
  s.end_time = r.number("end_time", positive);
  s.dt = r.number_or_auto("dt", positive);
  s.dt_safety = r.number_or("dt_safety", s.dt_safety, Range{0.0, 1.0, false, true});
  s.stable_step = r.choice<StepBound>(
      "stable_step", {{"gershgorin", StepBound::gershgorin}, {"eigenvalue", StepBound::eigenvalue}},
      s.stable_step);
  s.status_interval = r.integer_or("status_interval", s.status_interval, 1);
  // the device keeps the history samples of one interval (diagnostics.cpp): bounded so the
  // buffer fits any device (2147483647 overflowed its size to 1.7e7 TiB)
  constexpr int most_status_steps = 1'000'000;
  if (s.status_interval > most_status_steps)
    r.fail("status_interval", fmt::format("expected an integer in [1, {}], got {}",
                                          most_status_steps, s.status_interval));
  s.precision = r.choice<Precision>(
      "precision", {{"float", Precision::single}, {"double", Precision::double_}}, s.precision);
  // A device index may be written as a number (device = 1); it is kept as its text.
  const toml::node* d = r.find("device");
  if (d && d->is_integer()) {
    if (d->as_integer()->get() < 0)
      r.fail("device", fmt::format("expected a device index >= 0, got {}", value_text(*d)));
    s.device = std::to_string(d->as_integer()->get());
  } else {
    s.device = r.string_or("device", s.device);
  }
  return s;
}

MeshSettings read_mesh(const Reader& r, const fs::path& scene_dir) {
  r.only(mesh_keys);
  MeshSettings m;
  m.file = (scene_dir / fs::path(r.string("file"))).lexically_normal();
  m.size = r.optional_number("size", positive);
  if (auto p = r.table("parameters")) {
    for (auto&& [k, v] : *r.find("parameters")->as_table()) {
      const std::string name(k.str());
      // each becomes a .geo assignment `name = value;` (host/mesh.cpp)
      const bool identifier = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                              std::all_of(name.begin(), name.end(), [](unsigned char c) {
                                return std::isalnum(c) || c == '_';
                              });
      if (!identifier)
        input_error(r.file(), p->key(name),
                    "expected a .geo variable name (letters, digits and _, not starting with a "
                    "digit)");
      m.parameters[name] = number_at(r.file(), p->key(name), v, any_number);
    }
  }
  if (r.find("max_triangles")) m.max_triangles = r.integer_or("max_triangles", 0, 1);
  return m;
}

Material read_material(const Reader& r) {
  r.only(material_keys);
  Material m;
  m.region = r.string("region");
  m.density = r.number("density", positive);
  m.young = r.number("young", positive);
  m.poisson = r.number("poisson", Range{-1.0, 0.5, false, false}); // bounds of a stable solid
  m.damping = r.number_or("damping", 0.0, non_negative);
  m.viscosity = r.number_or("viscosity", 0.0, non_negative);
  if (m.damping > 0 && m.viscosity > 0)
    input_error(r.file(), r.key("viscosity"),
                "give damping (xi, relative to each element) or viscosity (Pa s), not both");
  m.fracture = r.choice<FractureModel>("fracture",
                                       {{"none", FractureModel::none},
                                        {"cohesive", FractureModel::cohesive},
                                        {"linear", FractureModel::linear}},
                                       FractureModel::none);
  m.joint = read_joint_params(r, m.fracture, "fracture");
  return m;
}

Joint read_joint(const Reader& r) {
  r.only(joint_keys);
  Joint j;
  j.curve = r.string("curve");
  auto model = r.choice<FractureModel>(
      "model", {{"linear", FractureModel::linear}, {"cohesive", FractureModel::cohesive}},
      FractureModel::linear);
  j.params = read_joint_params(r, model, "model");
  j.failed = r.choice<bool>("state", {{"intact", false}, {"failed", true}}, false);
  return j;
}

// ---------------------------------------------------------------------------------------------
// Joint sets.

// A scatter's spelling in messages.
std::string_view scatter_name(Scatter d) {
  switch (d) {
  case Scatter::fixed:
    return "fixed";
  case Scatter::normal:
    return "normal";
  case Scatter::fisher:
    return "fisher";
  case Scatter::exponential:
    return "exponential";
  case Scatter::lognormal:
    return "lognormal";
  }
  return "?";
}

// `distribution` chooses among `options`; its spread key is required where `needs_spread` is,
// and refused elsewhere (a spread that does nothing must not pass silently).
Scatter read_scatter(const Reader& r, std::string_view distribution, std::string_view spread,
                     const std::vector<std::pair<std::string_view, Scatter>>& options,
                     std::initializer_list<Scatter> needs_spread, double& spread_value) {
  const Scatter d = r.choice<Scatter>(distribution, options, Scatter::fixed);
  const bool needed = std::find(needs_spread.begin(), needs_spread.end(), d) != needs_spread.end();
  if (!needed)
    r.not_with(spread, fmt::format("not used with {} = \"{}\"", distribution, scatter_name(d)));
  else
    spread_value = r.number(spread, positive);
  return d;
}

// `segments = [[x0, y0, x1, y1], ...]`.
std::vector<Segment> read_segments(const Reader& r) {
  const toml::node* n = r.find("segments");
  auto a = n->as_array();
  if (!a || a->empty())
    r.fail("segments", fmt::format("expected a non-empty array of [x0, y0, x1, y1], got {}",
                                   a ? "an empty array" : describe(*n)));
  std::vector<Segment> segments;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string key = fmt::format("{}.{}", r.key("segments"), i);
    auto q = a->get(i)->as_array();
    if (!q || q->size() != 4)
      input_error(r.file(), key,
                  fmt::format("expected [x0, y0, x1, y1], got {}",
                              q ? fmt::format("an array of {}", q->size()) : describe(*a->get(i))));
    std::array<double, 4> v{};
    for (std::size_t k = 0; k < 4; ++k)
      v[k] = number_at(r.file(), fmt::format("{}.{}", key, k), *q->get(k), any_number);
    if (v[0] == v[2] && v[1] == v[3])
      input_error(r.file(), key, "a joint of zero length (both ends at one point)");
    segments.push_back({{v[0], v[1]}, {v[2], v[3]}});
  }
  return segments;
}

std::string trimmed(std::string_view s) {
  const auto space = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && space(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && space(s.back()))
    s.remove_suffix(1);
  return std::string(s);
}

std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trimmed(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

// A DFN as CSV: the header x0,y0,x1,y1 or x0,y0,x1,y1,set, then one segment per line; with
// `set` given, only the rows of that set.
std::vector<Segment> read_dfn(const Reader& r, const fs::path& file,
                              const std::optional<std::string>& set) {
  std::ifstream in(file, std::ios::binary);
  if (!in || fs::is_directory(file))
    r.fail("file", fmt::format("cannot read the joint file {}", file.string()));
  const auto bad = [&](int line, const std::string& what) {
    r.fail("file", fmt::format("{}, line {}: {}", file.string(), line, what));
  };
  const std::vector<std::string> four = {"x0", "y0", "x1", "y1"};
  std::vector<Segment> segments;
  std::size_t columns = 0;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (trimmed(text).empty()) continue;
    const auto fields = csv_fields(text);
    if (columns == 0) {
      std::vector<std::string> five = four;
      five.push_back("set");
      if (fields != four && fields != five)
        bad(line, fmt::format("expected the header x0,y0,x1,y1,set (or x0,y0,x1,y1), got \"{}\"",
                              trimmed(text)));
      columns = fields.size();
      if (set && columns == 4) bad(line, "file_set is given, but the file has no set column");
      continue;
    }
    if (fields.size() != columns)
      bad(line, fmt::format("expected {} comma-separated values, got {}", columns, fields.size()));
    if (set && fields[4] != *set) continue;
    std::array<double, 4> v{};
    for (std::size_t k = 0; k < 4; ++k) {
      const std::string& f = fields[k];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v[k]);
      if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v[k]))
        bad(line, fmt::format("{}: expected a finite number, got \"{}\"", four[k], f));
    }
    if (v[0] == v[2] && v[1] == v[3]) bad(line, "a joint of zero length (both ends at one point)");
    segments.push_back({{v[0], v[1]}, {v[2], v[3]}});
  }
  if (columns == 0) r.fail("file", fmt::format("{}: no header, the file is empty", file.string()));
  if (segments.empty())
    r.fail("file", set ? fmt::format("{}: no row has set = {}", file.string(), *set)
                       : fmt::format("{}: no joints after the header", file.string()));
  return segments;
}

JointSet read_joint_set(const Reader& r, const fs::path& scene_dir) {
  r.only(joint_set_keys);
  JointSet j;
  j.region = r.string("region");
  // A set has one source of traces: statistics (angle, spacing, ...), a list, or a file.
  const char* sources[] = {"angle", "segments", "file"};
  const char* given = nullptr;
  for (const char* k : sources)
    if (r.has(k)) {
      if (given)
        r.fail(k, fmt::format("give one of angle, segments and file, not {} and {}", given, k));
      given = k;
    }
  if (!given)
    r.fail("angle", missing + " (give angle and spacing for a generated set, or segments or "
                              "file for explicit joints)");
  j.generated = std::string_view(given) == "angle";
  if (!j.generated)
    for (auto k : {"angle_distribution", "angle_scatter", "spacing", "spacing_distribution",
                   "spacing_spread", "origin", "trace_length", "trace_distribution", "trace_spread",
                   "persistence", "seed"})
      r.not_with(
          k, fmt::format("only used by a generated set (with angle), this one gives {}", given));
  if (std::string_view(given) != "file") r.not_with("file_set", "only used with file");
  if (j.generated) {
    j.angle = r.number("angle");
    j.angle_distribution = read_scatter(
        r, "angle_distribution", "angle_scatter",
        {{"fixed", Scatter::fixed}, {"normal", Scatter::normal}, {"fisher", Scatter::fisher}},
        {Scatter::normal, Scatter::fisher}, j.angle_scatter);
    j.spacing = r.number("spacing", positive);
    const std::vector<std::pair<std::string_view, Scatter>> lengths = {
        {"fixed", Scatter::fixed},
        {"exponential", Scatter::exponential},
        {"lognormal", Scatter::lognormal}};
    j.spacing_distribution = read_scatter(r, "spacing_distribution", "spacing_spread", lengths,
                                          {Scatter::lognormal}, j.spacing_spread);
    if (r.has("origin")) j.origin = r.pair("origin");
    const toml::node* t = r.find("trace_length");
    const bool persistent = !t || (t->is_string() && t->as_string()->get() == "persistent");
    if (!persistent) {
      if (!t->is_number())
        r.fail("trace_length",
               fmt::format("expected \"persistent\" or a number > 0, got {}", describe(*t)));
      j.trace_length = r.number("trace_length", positive);
      j.trace_distribution = read_scatter(r, "trace_distribution", "trace_spread", lengths,
                                          {Scatter::lognormal}, j.trace_spread);
      // 1 would leave no rock bridge: that is a persistent set
      j.persistence = r.number("persistence", Range{0.0, 1.0, false, false});
    } else {
      for (auto k : {"trace_distribution", "trace_spread", "persistence"})
        r.not_with(k, "only used with a finite trace_length, this set is persistent");
    }
    j.seed = static_cast<std::uint64_t>(r.integer_or("seed", 0, 0));
  } else if (r.has("segments")) {
    j.segments = read_segments(r);
  } else {
    std::optional<std::string> set;
    if (const toml::node* n = r.find("file_set")) {
      if (n->is_integer())
        set = std::to_string(n->as_integer()->get());
      else
        set = r.string("file_set");
    }
    j.segments = read_dfn(r, (scene_dir / fs::path(r.string("file"))).lexically_normal(), set);
  }
  j.min_length = r.number_or("min_length", 0.0, non_negative);
  j.merge_tolerance = r.number_or("merge_tolerance", 0.0, non_negative);
  j.min_crossing_angle = r.number_or("min_crossing_angle", 0.0, Range{0.0, 45.0, true, true});
  auto model = r.choice<FractureModel>(
      "model", {{"linear", FractureModel::linear}, {"cohesive", FractureModel::cohesive}},
      FractureModel::linear);
  j.params = read_joint_params(r, model, "model");
  j.failed = r.choice<bool>("state", {{"intact", false}, {"failed", true}}, false);
  return j;
}

ContactSettings read_contact(const Reader& r) {
  r.only(contact_keys);
  ContactSettings c;
  c.penalty = r.number_or_auto("penalty", positive);
  c.tangential_penalty = r.number_or_auto("tangential_penalty", positive);
  c.buffer = r.number_or_auto("buffer", positive);
  c.friction = r.number_or("friction", c.friction, non_negative);
  return c;
}

Boundary read_boundary(const Reader& r) {
  r.only(boundary_keys);
  Boundary b;
  b.curve = r.string("curve");
  const std::vector<std::pair<std::string_view, BoundaryType>> types = {
      {"fixed", BoundaryType::fixed},
      {"velocity", BoundaryType::velocity},
      {"traction", BoundaryType::traction},
      {"pressure", BoundaryType::pressure},
      {"viscous", BoundaryType::viscous}};
  b.type = r.choice<BoundaryType>("type", types, {});
  auto name_of = [&](BoundaryType t) {
    for (auto& [name, value] : types)
      if (value == t) return name;
    return std::string_view("?");
  };
  // Each load key belongs to one type; elsewhere it would be ignored, so it is refused.
  const std::pair<std::string_view, BoundaryType> owners[] = {
      {"fix", BoundaryType::fixed},   {"vx", BoundaryType::velocity},
      {"vy", BoundaryType::velocity}, {"tx", BoundaryType::traction},
      {"ty", BoundaryType::traction}, {"pressure", BoundaryType::pressure},
      {"wave", BoundaryType::viscous}};
  for (auto& [k, owner] : owners)
    if (owner != b.type)
      r.not_with(k, fmt::format("only allowed for type = \"{}\", this boundary has type = \"{}\"",
                                name_of(owner), name_of(b.type)));
  switch (b.type) {
  case BoundaryType::fixed:
    b.fix = r.choice<int>("fix", fix_options, fix_xy);
    break;
  case BoundaryType::velocity:
    b.vx = optional_history(r, "vx");
    b.vy = optional_history(r, "vy");
    if (!b.vx && !b.vy) r.fail("vx", missing + " (a velocity boundary needs vx, vy or both)");
    break;
  case BoundaryType::traction:
    b.tx = optional_history(r, "tx");
    b.ty = optional_history(r, "ty");
    if (!b.tx && !b.ty) r.fail("tx", missing + " (a traction boundary needs tx, ty or both)");
    break;
  case BoundaryType::pressure:
    b.pressure = optional_history(r, "pressure");
    if (!b.pressure) r.fail("pressure", missing + " (a pressure boundary needs pressure)");
    break;
  case BoundaryType::viscous:
    if (auto w = r.table("wave")) b.wave = read_wave(*w);
    break;
  }
  return b;
}

Constraint read_constraint(const Reader& r) {
  r.only(constraint_keys);
  Constraint c;
  c.where = r.string("where");
  c.fix = r.choice<int>("fix", fix_options, fix_xy);
  return c;
}

InitialStress read_initial_stress(const Reader& r) {
  r.only(initial_stress_keys);
  InitialStress s;
  s.type = r.choice<InitialStress::Type>(
      "type",
      {{"uniform", InitialStress::Type::uniform}, {"geostatic", InitialStress::Type::geostatic}},
      InitialStress::Type::uniform);
  const bool uniform = s.type == InitialStress::Type::uniform;
  for (auto k : {"sxx", "syy", "sxy"})
    if (!uniform) r.not_with(k, "only allowed for type = \"uniform\", this one is \"geostatic\"");
  for (auto k : {"surface_y", "k0"})
    if (uniform) r.not_with(k, "only allowed for type = \"geostatic\", this one is \"uniform\"");
  if (uniform) {
    s.sxx = r.number_or("sxx", 0.0);
    s.syy = r.number_or("syy", 0.0);
    s.sxy = r.number_or("sxy", 0.0);
  } else {
    s.surface_y = r.number_or("surface_y", s.surface_y);
    s.k0 = r.number_or("k0", s.k0, non_negative);
  }
  return s;
}

Borehole read_borehole(const Reader& r) {
  r.only(borehole_keys);
  Borehole b;
  b.curve = r.string("curve");
  b.center = r.pair("center");
  b.radius = r.number("radius", positive);
  b.detonation_time = r.number_or("detonation_time", 0.0, non_negative);
  // P0 has one source (SPEC 7): given, or computed from the explosive.
  if (r.has("peak_pressure") && r.has("explosive"))
    r.fail("peak_pressure", "give either peak_pressure or explosive, not both");
  if (!r.has("peak_pressure") && !r.has("explosive"))
    r.fail("peak_pressure", missing + " (give peak_pressure or explosive)");
  b.peak_pressure = r.optional_number("peak_pressure", positive);
  if (auto e = r.table("explosive")) {
    e->only(explosive_keys);
    Explosive x;
    x.density = e->number("density", positive);
    x.detonation_velocity = e->number("detonation_velocity", positive);
    x.gamma = e->number_or("gamma", x.gamma, above_one);
    // A decoupled charge sits inside the hole: d_c <= d_b = 2 R0.
    x.charge_diameter =
        e->optional_number("charge_diameter", Range{0.0, 2.0 * b.radius, false, true});
    b.explosive = x;
  }
  b.rise_time = r.number_or("rise_time", b.rise_time, non_negative);
  b.decay_time = r.number_or("decay_time", b.decay_time, positive);
  b.gamma = r.number_or("gamma", b.gamma, above_one);
  b.gas = r.boolean_or("gas", b.gas);
  if (!b.gas) r.not_with("gas_in_cracks", "only used with gas = true");
  b.gas_in_cracks = r.boolean_or("gas_in_cracks", b.gas_in_cracks);
  b.gas_velocity = r.number_or("gas_velocity", b.gas_velocity, non_negative);
  b.chamber_area = r.choice<Borehole::AreaMethod>(
      "chamber_area",
      {{"exact", Borehole::AreaMethod::exact}, {"approx", Borehole::AreaMethod::approx}},
      b.chamber_area);
  // the approximate area is the free area within the gas front, which the borehole alone has not
  if (!b.gas_in_cracks && b.chamber_area == Borehole::AreaMethod::approx)
    r.fail("chamber_area", "expected \"exact\" with gas_in_cracks = false (the approximate area "
                           "is that within the gas front, and the gas enters no crack)");
  b.refresh_interval = r.integer_or("refresh_interval", b.refresh_interval, 1);
  b.refresh_overlap = r.boolean_or("refresh_overlap", b.refresh_overlap);
  b.vent = r.boolean_or("vent", b.vent);
  b.vent_time = r.number_or("vent_time", b.vent_time, positive);
  return b;
}

Monitor read_monitor(const Reader& r) {
  r.only(monitor_keys);
  Monitor m;
  m.name = r.string("name");
  // The name becomes an HDF5 group and part of CSV column names (monitor_<name>_vx).
  bool plain = std::all_of(m.name.begin(), m.name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
  if (!plain)
    r.fail("name",
           fmt::format("expected letters, digits, '_', '-' or '.' (the name is used in output "
                       "column and group names), got \"{}\"",
                       m.name));
  m.point = r.pair("point");
  return m;
}

InitialVelocity read_initial_velocity(const Reader& r) {
  r.only(initial_velocity_keys);
  InitialVelocity v;
  v.region = r.string("region");
  v.v = r.pair("v");
  return v;
}

Gravity read_gravity(const Reader& r) {
  r.only(gravity_keys);
  Gravity g;
  g.g = r.pair("g");
  g.ramp = r.number_or("ramp", g.ramp, non_negative);
  return g;
}

OutputSettings read_output(const Reader* r, const std::string& run_name) {
  OutputSettings o;
  // Relative to the working directory, as the user typed it (DESIGN "Scene file").
  o.dir = fs::path("results") / run_name;
  if (!r) return o;
  r->only(output_keys);
  o.dir = r->string_or("dir", o.dir.string());
  o.history_interval = r->number_or("history_interval", o.history_interval, non_negative);
  o.frame_interval = r->number_or("frame_interval", o.frame_interval, non_negative);
  o.checkpoint_interval = r->number_or("checkpoint_interval", o.checkpoint_interval, non_negative);
  o.checkpoint_every_s = r->number_or("checkpoint_every_s", o.checkpoint_every_s, non_negative);
  o.oversize = r->number_or("oversize", o.oversize, positive);
  o.overlap = r->boolean_or("overlap", o.overlap);
  o.overlap_interval = r->number_or("overlap_interval", o.overlap_interval, non_negative);
  o.energy_interval = r->number_or("energy_interval", o.energy_interval, non_negative);
  return o;
}

// Every value under `node` as (dotted path, text): numbers as the shortest text that reads back
// to the same double (so 50 and 50.0 are one value), strings quoted.
void flatten(const toml::node& node, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& out) {
  const auto key = [&](std::string_view k) {
    return path.empty() ? std::string(k) : path + "." + std::string(k);
  };
  if (const toml::table* t = node.as_table()) {
    for (const auto& [k, v] : *t)
      flatten(v, key(k.str()), out);
  } else if (const toml::array* a = node.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i)
      flatten(*a->get(i), key(std::to_string(i)), out);
  } else if (const auto i = node.value_exact<std::int64_t>()) {
    out.emplace_back(path, fmt::format("{}", double(*i)));
  } else if (const auto d = node.value_exact<double>()) {
    out.emplace_back(path, fmt::format("{}", *d));
  } else if (const auto b = node.value_exact<bool>()) {
    out.emplace_back(path, *b ? "true" : "false");
  } else if (const auto str = node.value_exact<std::string>()) {
    std::string quoted = "\"";
    for (const char c : *str)
      quoted += c == '\n' ? std::string("\\n") : std::string(1, c); // one line per value
    out.emplace_back(path, quoted + "\"");
  } else {
    std::ostringstream text; // dates and times
    node.visit([&](const auto& v) { text << v; });
    out.emplace_back(path, text.str());
  }
}

Scene build_scene(const fs::path& file, const toml::table& root) {
  Reader r(file, root, "");
  r.only(root_keys);
  Scene s;
  s.file = file;
  s.dir = fs::absolute(file).lexically_normal().parent_path();
  s.run = read_run(r.required_table("run"));
  s.mesh = read_mesh(r.required_table("mesh"), s.dir);

  Unique regions, joint_curves, holes, monitors, velocity_regions;
  each_table(r, "material", [&](const Reader& m) {
    s.materials.push_back(read_material(m));
    regions.check(m, "region", s.materials.back().region);
  });
  if (s.materials.empty()) r.fail("material", missing + " (at least one [[material]] table)");
  each_table(r, "joint", [&](const Reader& j) {
    s.joints.push_back(read_joint(j));
    joint_curves.check(j, "curve", s.joints.back().curve);
  });
  each_table(r, "joint_set",
             [&](const Reader& j) { s.joint_sets.push_back(read_joint_set(j, s.dir)); });
  if (auto c = r.table("contact")) s.contact = read_contact(*c);
  // Two conditions of one type on one curve would both act (two dashpots, twice the load):
  // always a slip of the pen, refused. Conditions of different types may share a curve.
  std::map<std::pair<std::string, int>, std::string> boundary_of;
  each_table(r, "boundary", [&](const Reader& b) {
    s.boundaries.push_back(read_boundary(b));
    const auto& added = s.boundaries.back();
    const auto [it, fresh] =
        boundary_of.emplace(std::pair{added.curve, static_cast<int>(added.type)}, b.key("curve"));
    if (!fresh)
      b.fail("curve", fmt::format("\"{}\" already has a condition of this type ({}): it would act "
                                  "twice; merge the two entries",
                                  added.curve, it->second));
  });
  each_table(r, "constraint",
             [&](const Reader& c) { s.constraints.push_back(read_constraint(c)); });
  if (auto i = r.table("initial_stress")) s.initial_stress = read_initial_stress(*i);
  each_table(r, "borehole", [&](const Reader& b) {
    s.boreholes.push_back(read_borehole(b));
    holes.check(b, "curve", s.boreholes.back().curve);
  });
  each_table(r, "monitor", [&](const Reader& m) {
    s.monitors.push_back(read_monitor(m));
    monitors.check(m, "name", s.monitors.back().name);
  });
  each_table(r, "initial_velocity", [&](const Reader& v) {
    s.initial_velocities.push_back(read_initial_velocity(v));
    velocity_regions.check(v, "region", s.initial_velocities.back().region);
  });
  if (auto g = r.table("gravity")) s.gravity = read_gravity(*g);
  auto out = r.table("output");
  s.output = read_output(out ? &*out : nullptr, s.run.name);
  return s;
}

} // namespace

Scene load_scene(const fs::path& file, const std::vector<std::string>& overrides,
                 const std::vector<std::string>& removals) {
  const auto unreadable = [&] {
    return InputError(fmt::format("{}: cannot read the scene file", file.string()));
  };
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw unreadable(); // a folder opens, but reads nothing
  std::ifstream in(file, std::ios::binary);
  if (!in) throw unreadable();
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw unreadable();

  toml::table root;
  try {
    root = toml::parse(text.str(), file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: line {}, column {}: {}", file.string(), e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const std::string& o : overrides)
    apply_override(root, o);
  for (const std::string& key : removals)
    remove_key(root, key);
  Scene scene = build_scene(file, root);
  flatten(root, "", scene.settings);
  std::sort(scene.settings.begin(), scene.settings.end());
  return scene;
}

} // namespace fdemcl
