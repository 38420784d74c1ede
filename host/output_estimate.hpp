// How much disk a run's outputs take, estimated before the run from the scene's output intervals
// and the model's size, so that a run a file system cannot hold is refused at the start rather
// than failing hours in (issue 14).
#pragma once

#include "model.hpp"
#include "scene.hpp"

#include <cstdint>
#include <string>

namespace fdemcl {

struct OutputEstimate {
  std::uintmax_t bytes = 0;
  std::string parts; // what the bytes are, e.g. "201 frames of about 1.8 MB, histories 0.5 MB"
};

// `bytes` for a message: "830 kB", "1.8 MB", "3.9e+04 GB".
std::string describe_bytes(double bytes);

// The outputs of a run of `scene` on `model` with step `dt`: frames, histories (CSV and HDF5),
// checkpoints (the newest two and one being written), the final state and fragments. The
// figures per node, triangle and joint are those of compressed frames and of the files of
// cases/jointed_blast and throw_blast: an estimate within a factor of about two.
OutputEstimate estimate_outputs(const Scene& scene, const Model& model, double dt);

} // namespace fdemcl
