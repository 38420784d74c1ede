// What the validation tests share: a scene written to a fresh temporary folder, a quiet run into
// a folder, and histories.csv (DESIGN.md "Outputs") read back into named columns.
#pragma once

#include "scene.hpp"
#include "solver.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdemcl::testing {

inline std::map<std::string, std::vector<double>>
read_histories_csv(const std::filesystem::path& f) {
  std::ifstream in(f);
  if (!in) throw std::runtime_error("cannot read " + f.string());
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string cell;
    if (names.empty()) {
      while (std::getline(s, cell, ','))
        names.push_back(cell);
      continue;
    }
    for (std::size_t i = 0; std::getline(s, cell, ','); ++i)
      columns[names.at(i)].push_back(std::strtod(cell.c_str(), nullptr)); // strtod: denormals too
  }
  return columns;
}

// Writes `toml` as scene.toml in a fresh folder fdemcl_<name> of the temporary directory.
inline std::filesystem::path write_scene(const std::string& name, const std::string& toml) {
  const auto dir = std::filesystem::temp_directory_path() / ("fdemcl_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.toml") << toml;
  return dir / "scene.toml";
}

// Runs `scene` without progress output, its results into `out`.
inline RunResult run_quietly(const Scene& scene, const std::filesystem::path& out) {
  RunOptions options;
  options.out_dir = out;
  options.quiet = true;
  return run_scene(scene, options);
}

} // namespace fdemcl::testing
