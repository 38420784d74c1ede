#include "state_file.hpp"

#include "atomic_file.hpp"
#include "hdf5_file.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;

namespace {

// What is inconsistent in `state` (sizes, node indices), or an empty string.
std::string final_state_problem(const FinalState& state) {
  const std::size_t nodes = state.x.size();
  if (state.v.size() != nodes)
    return fmt::format("/v has {} rows, expected one per node of /x ({})", state.v.size(), nodes);
  if (state.joint_flags.size() != state.joint_nodes.size())
    return fmt::format("/joint_flags has {} entries, expected one per row of /joint_nodes ({})",
                       state.joint_flags.size(), state.joint_nodes.size());
  const auto bad = [nodes](std::int32_t p) {
    return p < 0 || static_cast<std::size_t>(p) >= nodes;
  };
  // fmt prints 0..-1 for no nodes at all; say so instead.
  const auto range = [nodes] {
    return nodes == 0 ? std::string("no nodes") : fmt::format("expected 0..{}", nodes - 1);
  };
  for (std::size_t t = 0; t < state.triangles.size(); ++t)
    for (const std::int32_t p : state.triangles[t])
      if (bad(p)) return fmt::format("/triangles row {} uses node {}, {}", t, p, range());
  for (std::size_t j = 0; j < state.joint_nodes.size(); ++j)
    for (const std::int32_t p : state.joint_nodes[j])
      if (bad(p)) return fmt::format("/joint_nodes row {} uses node {}, {}", j, p, range());
  return {};
}

void write_final_state_h5(const fs::path& tmp, const fs::path& file, const FinalState& state) {
  h5::File h5 = h5::File::create(tmp, file);
  h5.write_rows("x", state.x);
  h5.write_rows("v", state.v);
  h5.write_rows("triangles", state.triangles);
  h5.write_rows("joint_nodes", state.joint_nodes);
  h5.write_vector("joint_flags", state.joint_flags);
  h5.write_attribute("time", state.time);
  h5.write_attribute("oversize", state.oversize);
  h5.close();
}

} // namespace

void write_final_state(const fs::path& dir, const FinalState& state) {
  const fs::path file = dir / "state.h5";
  if (const std::string problem = final_state_problem(state); !problem.empty())
    throw std::invalid_argument(fmt::format("{}: {}", file.string(), problem));
  write_atomically(file, [&](const fs::path& tmp) { write_final_state_h5(tmp, file, state); });
}

FinalState read_final_state(const fs::path& dir) {
  const fs::path file = dir / "state.h5";
  std::error_code error;
  if (!fs::is_regular_file(file, error))
    h5::fail(file, "no such file (is this the output folder of a finished run?)");
  const h5::File h5 = h5::File::open(file);
  FinalState state;
  state.x = h5.read_rows<double, 2>("x");
  state.v = h5.read_rows<double, 2>("v");
  state.triangles = h5.read_rows<std::int32_t, 3>("triangles");
  state.joint_nodes = h5.read_rows<std::int32_t, 4>("joint_nodes");
  state.joint_flags = h5.read_vector<std::int32_t>("joint_flags");
  state.time = h5.read_number_attribute("time");
  state.oversize = h5.read_number_attribute("oversize");
  if (const std::string problem = final_state_problem(state); !problem.empty())
    h5::fail(file, problem);
  return state;
}

} // namespace fdemcl
