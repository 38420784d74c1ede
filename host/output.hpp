// Results on disk (DESIGN.md "Outputs"), one header per kind of file: histories (HDF5 + CSV),
// frames (VTK .vtu + .pvd), the final state (state.h5) and summary.json. Every file is written
// to a temporary name in the same folder and renamed (atomic_file.hpp), so a crash never leaves a
// torn file. This header gathers them for the solver, which writes them all.
#pragma once

#include "atomic_file.hpp"
#include "histories.hpp"
#include "json.hpp"
#include "state_file.hpp"
#include "vtk_frames.hpp"

#include <filesystem>

namespace fdemcl {

// Writes dir/summary.json (json_text: keys in the order set, non-finite numbers as null).
void write_summary(const std::filesystem::path& dir, const Json& summary);

} // namespace fdemcl
