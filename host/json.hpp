// JSON for summary.json and the bench report. nlohmann's ordered_json keeps keys in the order
// they were set, so related figures stay together in the files people read and diff.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace fdemcl {

using Json = nlohmann::ordered_json;

// Text indented by two spaces. Doubles read back to the same value, and a whole double keeps its
// ".0" so that readers (Python's json) still see a float; non-finite numbers become null (JSON has
// no NaN or infinity); bytes that are not UTF-8 (a scene path, say) become U+FFFD instead of
// failing a finished run.
std::string json_text(const Json& value);

// Writes json_text(value) and a newline to `file`, atomically.
void write_json(const std::filesystem::path& file, const Json& value);

} // namespace fdemcl
