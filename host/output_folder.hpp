// A run's output folder (DESIGN.md "Outputs"), claimed for the run: one run at a time, and never
// the outputs of two runs side by side.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace fdemcl {

// A run that continues the run of its folder from one of its checkpoints keeps what that run
// wrote up to the checkpoint.
struct FolderContinuation {
  int frames = 0;     // frames written up to the checkpoint: frames/*_NNNN.vtu, NNNN < frames
  int checkpoint = 0; // the checkpoint's sequence number
};

class OutputFolder {
public:
  // Creates `dir` if missing and locks it for this process (flock on DIR/.fdemcl.lock, which
  // the system releases however the process ends, kill -9 included): a second run into the same
  // folder is refused as bad input (`what` names where the folder came from: "--out" or
  // "SCENE: output.dir"). Then removes what a previous run left there (histories, summary,
  // fragments, state, frames, checkpoints, and temporaries of atomic writes that a killed run
  // left), so that a run that stops early leaves only its own outputs. A `continuation` keeps
  // the frames and checkpoints up to its checkpoint and removes those after it (which the
  // interrupted run may have written before it stopped).
  OutputFolder(const std::filesystem::path& dir, const std::string& what,
               std::optional<FolderContinuation> continuation = std::nullopt);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

private:
  int lock_ = -1;
};

} // namespace fdemcl
