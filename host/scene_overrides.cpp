// --set overrides: parsing "KEY=VALUE" and walking the dotted key into the TOML tree.
#include "scene_overrides.hpp"

#include "toml_reader.hpp"

#include <charconv>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

namespace fdemcl {

namespace fs = std::filesystem;
using toml_reader::describe;

namespace {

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

} // namespace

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

} // namespace fdemcl
