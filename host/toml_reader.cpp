// The typed TOML reader behind the scene parser: value checks and the wording of their errors.
#include "toml_reader.hpp"

#include <algorithm>
#include <climits>
#include <cmath>

namespace fdemcl::toml_reader {

namespace fs = std::filesystem;

namespace {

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

} // namespace

std::string number_text(double x) {
  return fmt::format("{}", x);
}

std::string value_text(const toml::node& n) {
  if (auto v = n.as_string()) return fmt::format("\"{}\"", v->get());
  if (auto v = n.as_integer()) return fmt::format("{}", v->get());
  if (auto v = n.as_floating_point()) return float_text(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  return {};
}

std::string describe(const toml::node& n) {
  std::string v = value_text(n);
  return v.empty() ? type_name(n) : fmt::format("{} ({})", type_name(n), v);
}

std::string join(const std::vector<std::string_view>& words, std::string_view quote) {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i)
    s += fmt::format("{}{}{}{}", i ? ", " : "", quote, words[i], quote);
  return s;
}

std::string Range::text() const {
  if (lo == -inf && hi == inf) return "";
  if (hi == inf) return fmt::format(" {} {}", lo_closed ? ">=" : ">", number_text(lo));
  if (lo == -inf) return fmt::format(" {} {}", hi_closed ? "<=" : "<", number_text(hi));
  return fmt::format(" in {}{}, {}{}", lo_closed ? '[' : '(', number_text(lo), number_text(hi),
                     hi_closed ? ']' : ')');
}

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

void Reader::only(const std::vector<std::string_view>& allowed) const {
  for (auto&& [k, v] : *table_) {
    (void)v;
    if (std::find(allowed.begin(), allowed.end(), k.str()) == allowed.end())
      fail(k.str(), fmt::format("unknown key (expected one of: {})", join(allowed)));
  }
}

double Reader::number(std::string_view k, Range r) const {
  const toml::node* n = find(k);
  if (!n) fail(k, missing);
  return number_at(*file_, key(k), *n, r);
}

std::optional<double> Reader::number_or_auto(std::string_view k, Range r) const {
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

int Reader::integer_or(std::string_view k, int fallback, int min) const {
  const toml::node* n = find(k);
  if (!n) return fallback;
  auto v = n->as_integer();
  if (!v || v->get() < min || v->get() > INT_MAX)
    fail(k,
         fmt::format("expected an integer >= {}, got {}", min, v ? value_text(*n) : describe(*n)));
  return static_cast<int>(v->get());
}

std::string Reader::string(std::string_view k) const {
  const toml::node* n = find(k);
  if (!n) fail(k, missing);
  return string_at(k, *n);
}

std::string Reader::string_or(std::string_view k, const std::string& fallback) const {
  const toml::node* n = find(k);
  return n ? string_at(k, *n) : fallback;
}

bool Reader::boolean_or(std::string_view k, bool fallback) const {
  const toml::node* n = find(k);
  if (!n) return fallback;
  auto v = n->as_boolean();
  if (!v) fail(k, fmt::format("expected a boolean (true or false), got {}", describe(*n)));
  return v->get();
}

std::array<double, 2> Reader::pair(std::string_view k) const {
  const toml::node* n = find(k);
  if (!n) fail(k, missing);
  auto a = n->as_array();
  if (!a || a->size() != 2)
    fail(k, fmt::format("expected an array of 2 numbers [x, y], got {}",
                        a ? fmt::format("an array of {}", a->size()) : describe(*n)));
  return {number_at(*file_, key(k) + ".0", *a->get(0), any_number),
          number_at(*file_, key(k) + ".1", *a->get(1), any_number)};
}

std::optional<Reader> Reader::table(std::string_view k) const {
  const toml::node* n = find(k);
  if (!n) return std::nullopt;
  auto t = n->as_table();
  if (!t) fail(k, fmt::format("expected a table, got {}", describe(*n)));
  return Reader(*file_, *t, key(k));
}

Reader Reader::required_table(std::string_view k) const {
  auto r = table(k);
  if (!r) fail(k, fmt::format("{} (a [{}] table)", missing, key(k)));
  return *r;
}

std::string Reader::string_at(std::string_view k, const toml::node& n) const {
  auto s = n.as_string();
  if (!s) fail(k, fmt::format("expected a string, got {}", describe(n)));
  if (s->get().empty()) fail(k, "expected a non-empty string, got \"\"");
  return s->get();
}

void Unique::check(const Reader& r, std::string_view k, const std::string& value) {
  auto [it, fresh] = first_.emplace(value, r.key(k));
  if (!fresh)
    r.fail(k, fmt::format("\"{}\" is already used by {} (each must be unique)", value, it->second));
}

} // namespace fdemcl::toml_reader
