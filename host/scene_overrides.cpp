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

namespace {

std::vector<std::string> split_key(const fs::path& option, const std::string& key) {
  if (key.empty()) input_error(option, key, "expected a non-empty KEY");
  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    auto dot = key.find('.', b);
    parts.push_back(key.substr(b, dot == std::string::npos ? std::string::npos : dot - b));
    if (parts.back().empty()) input_error(option, key, "empty component in the dotted key");
    if (dot == std::string::npos) break;
    b = dot + 1;
  }
  return parts;
}

// Item `part` of array `a` (whose dotted path is `walked`), or an error naming the option.
std::size_t item_index(const fs::path& option, const std::string& key, const std::string& walked,
                       const toml::array& a, const std::string& part) {
  const auto index = parse_index(part);
  if (!index)
    input_error(option, key,
                fmt::format("{} is an array: expected an item index, got \"{}\"", walked, part));
  if (*index >= a.size())
    input_error(option, key,
                fmt::format("index {} is past the end of {} ({} item{})", *index, walked, a.size(),
                            a.size() == 1 ? "" : "s"));
  return *index;
}

// The table or array that holds the key's last component, walked from the root. With `create`
// (--set) missing tables on the way are made; without (--unset) a missing one is an error.
// `walked` is set to the parent's dotted path, for messages.
toml::node* parent_of(toml::table& root, const fs::path& option, const std::string& key,
                      const std::vector<std::string>& parts, bool create, std::string& walked) {
  toml::node* cur = &root;
  walked.clear();
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& part = parts[i];
    if (auto t = cur->as_table()) {
      if (!t->contains(part)) {
        if (!create) input_error(option, key, fmt::format("the scene has no \"{}\"", part));
        t->insert(part, toml::table{}); // new sections may be set whole
      }
      cur = t->get(part);
    } else if (auto a = cur->as_array()) {
      cur = a->get(item_index(option, key, walked, *a, part));
    } else {
      input_error(option, key,
                  fmt::format("{} is {}, so it has no key \"{}\"", walked, describe(*cur), part));
    }
    walked += (walked.empty() ? "" : ".") + part;
  }
  if (!cur->is_table() && !cur->is_array())
    input_error(
        option, key,
        fmt::format("{} is {}, so it has no key \"{}\"", walked, describe(*cur), parts.back()));
  return cur;
}

} // namespace

void apply_override(toml::table& root, const std::string& text) {
  const fs::path set = "--set";
  auto eq = text.find('=');
  if (eq == std::string::npos) input_error(set, text, "expected KEY=VALUE (no '=' found)");
  const std::string key = trim(std::string_view(text).substr(0, eq));
  const std::string value = trim(std::string_view(text).substr(eq + 1));
  if (key.empty()) input_error(set, text, "expected KEY=VALUE with a non-empty KEY");
  const auto parts = split_key(set, key);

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

  std::string walked;
  toml::node* parent = parent_of(root, set, key, parts, true, walked);
  const std::string& last = parts.back();
  if (auto t = parent->as_table()) {
    t->insert_or_assign(last, std::move(new_value));
    return;
  }
  auto& a = *parent->as_array();
  const auto index = static_cast<std::ptrdiff_t>(item_index(set, key, walked, a, last));
  a.replace(a.cbegin() + index, std::move(new_value));
}

void remove_key(toml::table& root, const std::string& text) {
  const fs::path unset = "--unset";
  const std::string key = trim(text);
  const auto parts = split_key(unset, key);
  std::string walked;
  toml::node* parent = parent_of(root, unset, key, parts, false, walked);
  const std::string& last = parts.back();
  if (auto t = parent->as_table()) {
    if (!t->contains(last))
      input_error(unset, key, fmt::format("the scene has no \"{}\" to remove", last));
    t->erase(last);
    return;
  }
  auto& a = *parent->as_array();
  const auto index = static_cast<std::ptrdiff_t>(item_index(unset, key, walked, a, last));
  a.erase(a.cbegin() + index);
}

} // namespace fdemcl
