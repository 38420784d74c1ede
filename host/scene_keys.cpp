// scene_keys(): the dotted paths of every key the scene reader accepts, for documentation and
// its test.
#include "scene_keys.hpp"
#include "scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

namespace fdemcl {

using namespace scene_tables;

std::vector<std::string> scene_keys() {
  // Tables below the root by dotted path; a key naming none of them is a value.
  const std::vector<std::pair<std::string_view, Keys>> tables = {
      {"run", run_keys},
      {"mesh", mesh_keys},
      {"material", material_keys},
      {"joint", joint_keys},
      {"joint_set", joint_set_keys},
      {"contact", contact_keys},
      {"boundary", boundary_keys},
      {"boundary.wave", {wave_kind_key}},
      {"constraint", constraint_keys},
      {"initial_stress", initial_stress_keys},
      {"borehole", borehole_keys},
      {"borehole.explosive", explosive_keys},
      {"monitor", monitor_keys},
      {"initial_velocity", initial_velocity_keys},
      {"gravity", gravity_keys},
      {"output", output_keys}};
  std::vector<std::string> keys;
  auto add = [&](auto&& self, const std::string& path) -> void {
    auto t = std::find_if(tables.begin(), tables.end(), [&](auto& e) { return e.first == path; });
    if (t == tables.end()) {
      keys.push_back(path);
      return;
    }
    if (path.find('.') != std::string::npos) keys.push_back(path); // a nested table is a key too
    for (std::string_view k : t->second)
      self(self, fmt::format("{}.{}", path, k));
  };
  for (std::string_view k : root_keys)
    add(add, std::string(k));
  for (const Keys* history : {&table_history_keys, &half_sine_keys, &ramp_keys})
    for (std::string_view k : *history) {
      std::string key = fmt::format("history.{}", k);
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
  return keys;
}

} // namespace fdemcl
