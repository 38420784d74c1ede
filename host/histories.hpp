// The time series of a run (DESIGN.md "Outputs"): histories.h5 and histories.csv, the same
// series in both.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fdemcl {

// Time series sampled at common times. Series names are HDF5 paths without the leading slash
// ("energy/kinetic", "monitor/A/vx", "borehole/0/pressure"); the CSV column is the name with '/'
// replaced by '_' ("monitor_A_vx").
struct Histories {
  std::vector<double> time;
  std::vector<std::pair<std::string, std::vector<double>>> series;

  // Adds a series and returns its index; its values are appended by the solver.
  std::size_t add(const std::string& name);
};

// Attributes stored on the HDF5 root (and as "# key: value" lines atop the CSV).
using Attributes = std::vector<std::pair<std::string, std::string>>;

// Writes dir/histories.h5 (datasets /time and one per series, in groups by path) and
// dir/histories.csv, each atomically. Throws std::invalid_argument (and writes nothing) for a
// series whose length differs from time's or whose name is not a relative path.
void write_histories(const std::filesystem::path& dir, const Histories& histories,
                     const Attributes& attributes);

} // namespace fdemcl
