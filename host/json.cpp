#include "json.hpp"

#include "atomic_file.hpp"

namespace fdemcl {

std::string json_text(const Json& value) {
  return value.dump(2, ' ', false, Json::error_handler_t::replace);
}

void write_json(const std::filesystem::path& file, const Json& value) {
  write_text_atomically(file, json_text(value) + "\n");
}

} // namespace fdemcl
