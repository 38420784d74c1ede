// Reads histories.csv (DESIGN.md "Outputs") into named columns, for validation tests.
#pragma once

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

} // namespace fdemcl::testing
