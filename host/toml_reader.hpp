// The typed, key-checking reader of TOML tables behind the scene parser (DESIGN.md "Scene
// file"): each read checks the type and the allowed range of one value, and every error names
// the file, the full dotted key and what was expected, because a user fixing a scene needs all
// three. It knows nothing about what the keys mean; scene.cpp does.
#pragma once

#include "input_error.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fdemcl::toml_reader {

constexpr double inf = std::numeric_limits<double>::infinity();

// How found values are described in messages: "expected a string, got an integer (5)".
std::string number_text(double x);
// The value alone: 0.7, -5, "abc", true; empty for tables, arrays and dates.
std::string value_text(const toml::node& n);
// Type and value: "an integer (5)".
std::string describe(const toml::node& n);
// "a, b, c", each word between `quote`s.
std::string join(const std::vector<std::string_view>& words, std::string_view quote = "");

inline const std::string missing = "required key is missing";

// Allowed intervals for numbers, written into the message ("a number in (-1, 0.5)").
struct Range {
  double lo = -inf, hi = inf;
  bool lo_closed = false, hi_closed = false;
  bool infinity_allowed = false; // `inf` is meaningful (an unbreakable strength)

  bool contains(double x) const {
    return (lo_closed ? x >= lo : x > lo) && (hi_closed ? x <= hi : x < hi);
  }
  std::string text() const;
};

constexpr Range any_number{};
constexpr Range positive{0.0, inf, false, false};
constexpr Range non_negative{0.0, inf, true, false};
constexpr Range angle{0.0, 90.0, true, false};        // degrees; tan(90) is infinite
constexpr Range strength{0.0, inf, true, true, true}; // Pa; inf = never fails
constexpr Range above_one{1.0, inf, false, false};    // adiabatic exponents

// Checks one node as a number; integers are accepted where a float is expected, because
// "density = 2650" is what people write. NaN and infinities are never physical input.
double number_at(const std::filesystem::path& file, const std::string& key, const toml::node& n,
                 Range r);

// One TOML table plus its dotted key prefix, so each section's parser is a short list of typed
// reads and every message carries the full key ("material.0.poisson").
class Reader {
public:
  Reader(const std::filesystem::path& file, const toml::table& table, std::string prefix)
      : file_(&file), table_(&table), prefix_(std::move(prefix)) {}

  const std::filesystem::path& file() const { return *file_; }
  std::string key(std::string_view k) const {
    return prefix_.empty() ? std::string(k) : fmt::format("{}.{}", prefix_, k);
  }
  const toml::node* find(std::string_view k) const { return table_->get(k); }
  bool has(std::string_view k) const { return table_->contains(k); }
  [[noreturn]] void fail(std::string_view k, const std::string& what) const {
    input_error(*file_, key(k), what);
  }

  // Unknown keys are errors: a misspelt key must not silently fall back to a default.
  void only(const std::vector<std::string_view>& allowed) const;
  // A key that belongs to the section, but not with the type or model chosen here.
  void not_with(std::string_view k, const std::string& why) const {
    if (has(k)) fail(k, why);
  }

  double number(std::string_view k, Range r = any_number) const;
  std::optional<double> optional_number(std::string_view k, Range r = any_number) const {
    if (!has(k)) return std::nullopt;
    return number(k, r);
  }
  double number_or(std::string_view k, double fallback, Range r = any_number) const {
    return optional_number(k, r).value_or(fallback);
  }
  // Missing or "auto": empty, and a later stage derives the value (e.g. penalty = 10 E).
  std::optional<double> number_or_auto(std::string_view k, Range r = any_number) const;

  int integer_or(std::string_view k, int fallback, int min) const;

  std::string string(std::string_view k) const;
  std::string string_or(std::string_view k, const std::string& fallback) const;

  bool boolean_or(std::string_view k, bool fallback) const;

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
  std::array<double, 2> pair(std::string_view k) const;

  std::optional<Reader> table(std::string_view k) const;
  Reader required_table(std::string_view k) const;

private:
  // Names and paths are strings; an empty one names nothing and is always a mistake.
  std::string string_at(std::string_view k, const toml::node& n) const;

  const std::filesystem::path* file_;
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
  void check(const Reader& r, std::string_view k, const std::string& value);

private:
  std::map<std::string, std::string> first_;
};

} // namespace fdemcl::toml_reader
