// Scene parsing and validation (DESIGN.md "Scene file"). Every value is checked here, once, so
// later stages can trust the Scene; each error names the file, the dotted key and what was
// expected, because a user fixing a scene needs all three.
#include "scene.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;

void input_error(const fs::path& file, const std::string& key, const std::string& what) {
  throw InputError(fmt::format("{}: {}: {}", file.string(), key, what));
}

double History::operator()(double t) const {
  switch (shape) {
  case Shape::constant:
    return value;
  case Shape::half_sine: {
    // One positive half period: a single pulse, zero before and after (SPEC 6).
    if (frequency <= 0.0 || t < start || t > start + 0.5 / frequency) return 0.0;
    return amplitude * std::sin(2.0 * std::numbers::pi * frequency * (t - start));
  }
  case Shape::ramp:
    if (t < start) return 0.0;
    if (duration <= 0.0 || t >= start + duration) return value; // duration 0 is a step
    return value * (t - start) / duration;
  case Shape::pulse: {
    // linear rise to value over `duration`, then exponential decay with `decay` (SPEC 7)
    if (t < start) return 0.0;
    const double s = t - start;
    if (s < duration) return value * s / duration;
    return value * std::exp(-(s - duration) / decay);
  }
  case Shape::table: {
    if (table.empty()) return 0.0;
    if (t <= table.front()[0]) return table.front()[1];
    if (t >= table.back()[0]) return table.back()[1];
    // First point with a time above t; the one before it starts the segment holding t.
    auto hi = std::upper_bound(table.begin(), table.end(), t,
                               [](double x, const std::array<double, 2>& p) { return x < p[0]; });
    auto lo = hi - 1;
    double w = (t - (*lo)[0]) / ((*hi)[0] - (*lo)[0]);
    return (*lo)[1] + w * ((*hi)[1] - (*lo)[1]);
  }
  }
  return 0.0;
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// How found values are described in messages: "expected a string, got an integer (5)".

std::string type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::table:
    return "a table";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a float";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::date:
    return "a date";
  case toml::node_type::time:
    return "a time";
  case toml::node_type::date_time:
    return "a date-time";
  default:
    return "nothing";
  }
}

// A float as TOML would write it, so 50.0 does not read as the integer 50.
std::string float_text(double x) {
  std::string s = fmt::format("{}", x);
  if (std::isfinite(x) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string number_text(double x) {
  return fmt::format("{}", x);
}

// The value alone: 0.7, -5, "abc", true; empty for tables, arrays and dates.
std::string value_text(const toml::node& n) {
  if (auto v = n.as_string()) return fmt::format("\"{}\"", v->get());
  if (auto v = n.as_integer()) return fmt::format("{}", v->get());
  if (auto v = n.as_floating_point()) return float_text(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  return {};
}

// Type and value: "an integer (5)".
std::string describe(const toml::node& n) {
  std::string v = value_text(n);
  return v.empty() ? type_name(n) : fmt::format("{} ({})", type_name(n), v);
}

std::string join(const std::vector<std::string_view>& words, std::string_view quote = "") {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i)
    s += fmt::format("{}{}{}{}", i ? ", " : "", quote, words[i], quote);
  return s;
}

const std::string missing = "required key is missing";

// ---------------------------------------------------------------------------------------------
// Allowed intervals for numbers, written into the message ("a number in (-1, 0.5)").

struct Range {
  double lo = -inf, hi = inf;
  bool lo_closed = false, hi_closed = false;
  bool infinity_allowed = false; // `inf` is meaningful (an unbreakable strength)

  bool contains(double x) const {
    return (lo_closed ? x >= lo : x > lo) && (hi_closed ? x <= hi : x < hi);
  }
  std::string text() const {
    if (lo == -inf && hi == inf) return "";
    if (hi == inf) return fmt::format(" {} {}", lo_closed ? ">=" : ">", number_text(lo));
    if (lo == -inf) return fmt::format(" {} {}", hi_closed ? "<=" : "<", number_text(hi));
    return fmt::format(" in {}{}, {}{}", lo_closed ? '[' : '(', number_text(lo), number_text(hi),
                       hi_closed ? ']' : ')');
  }
};

constexpr Range any_number{};
constexpr Range positive{0.0, inf, false, false};
constexpr Range non_negative{0.0, inf, true, false};
constexpr Range angle{0.0, 90.0, true, false};        // degrees; tan(90) is infinite
constexpr Range strength{0.0, inf, true, true, true}; // Pa; inf = never fails
constexpr Range above_one{1.0, inf, false, false};    // adiabatic exponents

// Checks one node as a number; integers are accepted where a float is expected, because
// "density = 2650" is what people write. NaN and infinities are never physical input.
double number_at(const fs::path& file, const std::string& key, const toml::node& n, Range r) {
  std::optional<double> x;
  if (auto v = n.as_floating_point()) x = v->get();
  if (auto v = n.as_integer()) x = static_cast<double>(v->get());
  if (!x) input_error(file, key, fmt::format("expected a number{}, got {}", r.text(), describe(n)));
  const bool allowed_infinity = r.infinity_allowed && *x == inf;
  if (!allowed_infinity && (!std::isfinite(*x) || !r.contains(*x)))
    input_error(file, key,
                fmt::format("expected a {}number{}, got {}", std::isfinite(*x) ? "" : "finite ",
                            r.text(), value_text(n)));
  return *x;
}

// ---------------------------------------------------------------------------------------------
// Reader: one TOML table plus its dotted key prefix, so each section's parser is a short list
// of typed reads and every message carries the full key ("material.0.poisson").

class Reader {
public:
  Reader(const fs::path& file, const toml::table& table, std::string prefix)
      : file_(&file), table_(&table), prefix_(std::move(prefix)) {}

  const fs::path& file() const { return *file_; }
  std::string key(std::string_view k) const {
    return prefix_.empty() ? std::string(k) : fmt::format("{}.{}", prefix_, k);
  }
  const toml::node* find(std::string_view k) const { return table_->get(k); }
  bool has(std::string_view k) const { return table_->contains(k); }
  [[noreturn]] void fail(std::string_view k, const std::string& what) const {
    input_error(*file_, key(k), what);
  }

  // Unknown keys are errors: a misspelt key must not silently fall back to a default.
  void only(const std::vector<std::string_view>& allowed) const {
    for (auto&& [k, v] : *table_) {
      (void)v;
      if (std::find(allowed.begin(), allowed.end(), k.str()) == allowed.end())
        fail(k.str(), fmt::format("unknown key (expected one of: {})", join(allowed)));
    }
  }
  // A key that belongs to the section, but not with the type or model chosen here.
  void not_with(std::string_view k, const std::string& why) const {
    if (has(k)) fail(k, why);
  }

  double number(std::string_view k, Range r = any_number) const {
    const toml::node* n = find(k);
    if (!n) fail(k, missing);
    return number_at(*file_, key(k), *n, r);
  }
  std::optional<double> optional_number(std::string_view k, Range r = any_number) const {
    if (!has(k)) return std::nullopt;
    return number(k, r);
  }
  double number_or(std::string_view k, double fallback, Range r = any_number) const {
    return optional_number(k, r).value_or(fallback);
  }
  // Missing or "auto": empty, and a later stage derives the value (e.g. penalty = 10 E).
  std::optional<double> number_or_auto(std::string_view k, Range r = any_number) const {
    const toml::node* n = find(k);
    if (!n) return std::nullopt;
    if (auto s = n->as_string()) {
      if (s->get() == "auto") return std::nullopt;
    } else if (n->is_number()) {
      double x = n->value<double>().value_or(0.0);
      if (std::isfinite(x) && r.contains(x)) return x;
    }
    fail(k, fmt::format("expected \"auto\" or a number{}, got {}", r.text(),
                        n->is_number() ? value_text(*n) : describe(*n)));
  }

  int integer_or(std::string_view k, int fallback, int min) const {
    const toml::node* n = find(k);
    if (!n) return fallback;
    auto v = n->as_integer();
    if (!v || v->get() < min || v->get() > INT_MAX)
      fail(k, fmt::format("expected an integer >= {}, got {}", min,
                          v ? value_text(*n) : describe(*n)));
    return static_cast<int>(v->get());
  }

  std::string string(std::string_view k) const {
    const toml::node* n = find(k);
    if (!n) fail(k, missing);
    return string_at(k, *n);
  }
  std::string string_or(std::string_view k, const std::string& fallback) const {
    const toml::node* n = find(k);
    return n ? string_at(k, *n) : fallback;
  }

  bool boolean_or(std::string_view k, bool fallback) const {
    const toml::node* n = find(k);
    if (!n) return fallback;
    auto v = n->as_boolean();
    if (!v) fail(k, fmt::format("expected a boolean (true or false), got {}", describe(*n)));
    return v->get();
  }

  // An enumeration spelt as a string; `fallback` empty makes the key required.
  template <class E>
  E choice(std::string_view k, const std::vector<std::pair<std::string_view, E>>& options,
           std::optional<E> fallback) const {
    const toml::node* n = find(k);
    if (!n) {
      if (!fallback) fail(k, missing);
      return *fallback;
    }
    auto s = n->as_string();
    if (s)
      for (auto& [name, value] : options)
        if (s->get() == name) return value;
    std::vector<std::string_view> names;
    for (auto& o : options)
      names.push_back(o.first);
    fail(k, fmt::format("expected {} of {}, got {}", s ? "one" : "a string, one", join(names, "\""),
                        s ? value_text(*n) : describe(*n)));
  }

  // A required point or vector written as [x, y].
  std::array<double, 2> pair(std::string_view k) const {
    const toml::node* n = find(k);
    if (!n) fail(k, missing);
    auto a = n->as_array();
    if (!a || a->size() != 2)
      fail(k, fmt::format("expected an array of 2 numbers [x, y], got {}",
                          a ? fmt::format("an array of {}", a->size()) : describe(*n)));
    return {number_at(*file_, key(k) + ".0", *a->get(0), any_number),
            number_at(*file_, key(k) + ".1", *a->get(1), any_number)};
  }

  std::optional<Reader> table(std::string_view k) const {
    const toml::node* n = find(k);
    if (!n) return std::nullopt;
    auto t = n->as_table();
    if (!t) fail(k, fmt::format("expected a table, got {}", describe(*n)));
    return Reader(*file_, *t, key(k));
  }
  Reader required_table(std::string_view k) const {
    auto r = table(k);
    if (!r) fail(k, fmt::format("{} (a [{}] table)", missing, key(k)));
    return *r;
  }

private:
  // Names and paths are strings; an empty one names nothing and is always a mistake.
  std::string string_at(std::string_view k, const toml::node& n) const {
    auto s = n.as_string();
    if (!s) fail(k, fmt::format("expected a string, got {}", describe(n)));
    if (s->get().empty()) fail(k, "expected a non-empty string, got \"\"");
    return s->get();
  }

  const fs::path* file_;
  const toml::table* table_;
  std::string prefix_;
};

// Calls fn(reader) for each table of the array of tables `name` ([[name]] in TOML).
template <class F> void each_table(const Reader& root, std::string_view name, F&& fn) {
  const toml::node* n = root.find(name);
  if (!n) return;
  auto a = n->as_array();
  if (!a)
    root.fail(name,
              fmt::format("expected an array of tables ([[{}]]), got {}", name, describe(*n)));
  for (std::size_t i = 0; i < a->size(); ++i) {
    std::string key = fmt::format("{}.{}", root.key(name), i);
    auto t = a->get(i)->as_table();
    if (!t)
      input_error(root.file(), key, fmt::format("expected a table, got {}", describe(*a->get(i))));
    fn(Reader(root.file(), *t, key));
  }
}

// Names that identify something (monitors, regions of materials) must not repeat: the second
// definition would silently win or clash in the output files.
class Unique {
public:
  void check(const Reader& r, std::string_view k, const std::string& value) {
    auto [it, fresh] = first_.emplace(value, r.key(k));
    if (!fresh)
      r.fail(k,
             fmt::format("\"{}\" is already used by {} (each must be unique)", value, it->second));
  }

private:
  std::map<std::string, std::string> first_;
};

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
  auto allow = [&](std::vector<std::string_view> keys) {
    if (!extra.empty()) keys.push_back(extra);
    r.only(keys);
  };
  History h;
  if (r.has("table")) {
    r.not_with("shape", "a table history takes no shape: give table = [[t, v], ...] alone");
    allow({"table"});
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
    allow({"shape", "frequency", "amplitude", "start"});
    h.frequency = r.number("frequency", positive);
    h.amplitude = r.number("amplitude");
  } else {
    allow({"shape", "value", "duration", "start"});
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
  w.kind = r.choice<WaveKind>("kind", {{"P", WaveKind::P}, {"S", WaveKind::S}}, WaveKind::P);
  w.velocity = history_table(r, "kind");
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

const std::vector<std::string_view> joint_keys = {
    "kn", "ks",  "tensile_strength", "cohesion", "friction_angle", "residual_friction_angle",
    "GI", "GII", "penalty"};

std::vector<std::string_view> with_joint_keys(std::vector<std::string_view> keys) {
  keys.insert(keys.end(), joint_keys.begin(), joint_keys.end());
  return keys;
}

// Joint parameters of a [[material]] (selector "fracture") or a [[joint]] (selector "model").
JointParams read_joint_params(const Reader& r, FractureModel model, std::string_view selector) {
  auto only_with = [&](std::string_view needs) {
    return fmt::format("only used with {} = {}, this one has {} = \"{}\"", selector, needs,
                       selector, model_name(model));
  };
  if (model != FractureModel::linear)
    for (auto k : {"kn", "ks", "residual_friction_angle"})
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
  r.only({"name", "end_time", "dt", "dt_safety", "status_interval", "precision", "device"});
  RunSettings s;
  s.name = r.string("name");
  // The name becomes the default output folder results/<name>: one folder, not a path.
  if (s.name.find('/') != std::string::npos)
    r.fail("name", fmt::format("expected a name without '/', got \"{}\"", s.name));
  s.end_time = r.number("end_time", positive);
  s.dt = r.number_or_auto("dt", positive);
  s.dt_safety = r.number_or("dt_safety", s.dt_safety, Range{0.0, 1.0, false, true});
  s.status_interval = r.integer_or("status_interval", s.status_interval, 1);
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
  r.only({"file", "size", "parameters"});
  MeshSettings m;
  m.file = (scene_dir / fs::path(r.string("file"))).lexically_normal();
  m.size = r.optional_number("size", positive);
  if (auto p = r.table("parameters")) {
    for (auto&& [k, v] : *r.find("parameters")->as_table())
      m.parameters[std::string(k.str())] = number_at(r.file(), p->key(k.str()), v, any_number);
  }
  return m;
}

Material read_material(const Reader& r) {
  r.only(with_joint_keys({"region", "density", "young", "poisson", "damping", "fracture"}));
  Material m;
  m.region = r.string("region");
  m.density = r.number("density", positive);
  m.young = r.number("young", positive);
  m.poisson = r.number("poisson", Range{-1.0, 0.5, false, false}); // bounds of a stable solid
  m.damping = r.number_or("damping", 0.0, non_negative);
  m.fracture = r.choice<FractureModel>("fracture",
                                       {{"none", FractureModel::none},
                                        {"cohesive", FractureModel::cohesive},
                                        {"linear", FractureModel::linear}},
                                       FractureModel::none);
  m.joint = read_joint_params(r, m.fracture, "fracture");
  return m;
}

Joint read_joint(const Reader& r) {
  r.only(with_joint_keys({"curve", "model", "state"}));
  Joint j;
  j.curve = r.string("curve");
  auto model = r.choice<FractureModel>(
      "model", {{"linear", FractureModel::linear}, {"cohesive", FractureModel::cohesive}},
      FractureModel::linear);
  j.params = read_joint_params(r, model, "model");
  j.failed = r.choice<bool>("state", {{"intact", false}, {"failed", true}}, false);
  return j;
}

ContactSettings read_contact(const Reader& r) {
  r.only({"penalty", "tangential_penalty", "friction", "buffer"});
  ContactSettings c;
  c.penalty = r.number_or_auto("penalty", positive);
  c.tangential_penalty = r.number_or_auto("tangential_penalty", positive);
  c.buffer = r.number_or_auto("buffer", positive);
  c.friction = r.number_or("friction", c.friction, non_negative);
  return c;
}

Boundary read_boundary(const Reader& r) {
  r.only({"curve", "type", "fix", "vx", "vy", "tx", "ty", "pressure", "wave"});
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
  r.only({"where", "fix"});
  Constraint c;
  c.where = r.string("where");
  c.fix = r.choice<int>("fix", fix_options, fix_xy);
  return c;
}

InitialStress read_initial_stress(const Reader& r) {
  r.only({"type", "sxx", "syy", "sxy", "surface_y", "k0"});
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
  r.only({"curve", "center", "radius", "detonation_time", "peak_pressure", "explosive", "rise_time",
          "decay_time", "gamma", "gas", "gas_velocity", "chamber_area", "refresh_interval", "vent",
          "vent_time"});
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
    e->only({"density", "detonation_velocity", "gamma", "charge_diameter"});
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
  b.gas_velocity = r.number_or("gas_velocity", b.gas_velocity, non_negative);
  b.chamber_area = r.choice<Borehole::AreaMethod>(
      "chamber_area",
      {{"exact", Borehole::AreaMethod::exact}, {"approx", Borehole::AreaMethod::approx}},
      b.chamber_area);
  b.refresh_interval = r.integer_or("refresh_interval", b.refresh_interval, 1);
  b.vent = r.boolean_or("vent", b.vent);
  b.vent_time = r.number_or("vent_time", b.vent_time, positive);
  return b;
}

Monitor read_monitor(const Reader& r) {
  r.only({"name", "point"});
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
  r.only({"region", "v"});
  InitialVelocity v;
  v.region = r.string("region");
  v.v = r.pair("v");
  return v;
}

Gravity read_gravity(const Reader& r) {
  r.only({"g", "ramp"});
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
  r->only({"dir", "history_interval", "frame_interval", "checkpoint_interval", "oversize"});
  o.dir = r->string_or("dir", o.dir.string());
  o.history_interval = r->number_or("history_interval", o.history_interval, non_negative);
  o.frame_interval = r->number_or("frame_interval", o.frame_interval, non_negative);
  o.checkpoint_interval = r->number_or("checkpoint_interval", o.checkpoint_interval, non_negative);
  // A key users will set expecting restart files must not be silently ignored.
  if (o.checkpoint_interval > 0)
    r->fail("checkpoint_interval", "checkpoints are not written by this version of fdemcl: "
                                   "expected 0 (or leave the key out)");
  o.oversize = r->number_or("oversize", o.oversize, positive);
  return o;
}

Scene build_scene(const fs::path& file, const toml::table& root) {
  Reader r(file, root, "");
  r.only({"run", "mesh", "material", "joint", "contact", "boundary", "constraint", "initial_stress",
          "borehole", "monitor", "initial_velocity", "gravity", "output"});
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
  if (auto c = r.table("contact")) s.contact = read_contact(*c);
  each_table(r, "boundary", [&](const Reader& b) { s.boundaries.push_back(read_boundary(b)); });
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

// ---------------------------------------------------------------------------------------------
// --set overrides: edit the TOML tree before validation, so an override is checked exactly like
// the same value written in the file.

std::string trim(std::string_view s) {
  const char* ws = " \t\r\n";
  auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(ws) - b + 1));
}

std::optional<std::size_t> parse_index(const std::string& s) {
  std::size_t i = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), i);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return i;
}

void apply_override(toml::table& root, const std::string& text) {
  const fs::path set = "--set";
  auto eq = text.find('=');
  if (eq == std::string::npos) input_error(set, text, "expected KEY=VALUE (no '=' found)");
  const std::string key = trim(std::string_view(text).substr(0, eq));
  const std::string value = trim(std::string_view(text).substr(eq + 1));
  if (key.empty()) input_error(set, text, "expected KEY=VALUE with a non-empty KEY");

  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    auto dot = key.find('.', b);
    parts.push_back(key.substr(b, dot == std::string::npos ? std::string::npos : dot - b));
    if (parts.back().empty()) input_error(set, key, "empty component in the dotted key");
    if (dot == std::string::npos) break;
    b = dot + 1;
  }

  // The value as TOML (numbers, booleans, arrays, inline tables, quoted strings); anything else
  // is a bare string, so --set run.precision=float needs no shell quoting.
  toml::table parsed;
  bool is_toml = false;
  try {
    parsed = toml::parse("v = " + value);
    is_toml = parsed.size() == 1 && parsed.contains("v");
  } catch (const toml::parse_error&) {
  }
  if (!is_toml) {
    parsed = toml::table{};
    parsed.insert("v", value);
  }
  toml::node& new_value = *parsed.get("v");

  toml::node* cur = &root;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (auto t = cur->as_table()) {
      if (last) {
        t->insert_or_assign(part, std::move(new_value));
        return;
      }
      if (!t->contains(part)) t->insert(part, toml::table{}); // new sections may be set whole
      cur = t->get(part);
    } else if (auto a = cur->as_array()) {
      auto index = parse_index(part);
      if (!index)
        input_error(
            set, key,
            fmt::format("{} is an array: expected an item index, got \"{}\"", walked, part));
      if (*index >= a->size())
        input_error(set, key,
                    fmt::format("index {} is past the end of {} ({} item{})", *index, walked,
                                a->size(), a->size() == 1 ? "" : "s"));
      if (last) {
        a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(*index), std::move(new_value));
        return;
      }
      cur = a->get(*index);
    } else {
      input_error(set, key,
                  fmt::format("{} is {}, so it has no key \"{}\"", walked, describe(*cur), part));
    }
    walked += (walked.empty() ? "" : ".") + part;
  }
}

} // namespace

Scene load_scene(const fs::path& file, const std::vector<std::string>& overrides) {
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
  return build_scene(file, root);
}

} // namespace fdemcl
