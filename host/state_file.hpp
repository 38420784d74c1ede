// state.h5: written once at the end of a run, read back by post-processing (`fdemcl fragments
// DIR`), so the reader checks everything it relies on and says what is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace fdemcl {

// The state a run ends in, for post-processing (fdemcl fragments DIR): current node positions
// and velocities, the triangles, and the joints (nodes a0, a1, b0, b1 and their flags bits, see
// kernels/fdem_shared.h JOINT_*), plus the scalar attributes given.
struct FinalState {
  double time = 0.0;
  std::vector<std::array<double, 2>> x, v;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<std::int32_t, 4>> joint_nodes;
  std::vector<std::int32_t> joint_flags;
  double oversize = 0.0; // the scene's oversize size for fragment statistics (m)
};

// Writes dir/state.h5 atomically: datasets /x (n x 2 double), /v (n x 2), /triangles (t x 3 int32),
// /joint_nodes (j x 4 int32), /joint_flags (j int32), attributes time and oversize (double)
// on the root. Empty joint arrays are written as zero-length datasets. Throws
// std::invalid_argument (and writes nothing) when v, joint_flags or a node index do not fit x.
void write_final_state(const std::filesystem::path& dir, const FinalState& state);

// Reads dir/state.h5; throws std::runtime_error naming the file and what is missing or malformed
// (wrong rank or shape, missing dataset or attribute, non-numeric data, sizes that disagree, node
// indices out of range) — callers turn it into exit code 2.
FinalState read_final_state(const std::filesystem::path& dir);

} // namespace fdemcl
