// A run's output folder (DESIGN.md "Outputs"), claimed for the run: one run at a time, and never
// the outputs of two runs side by side.
#pragma once

#include <filesystem>
#include <string>

namespace fdemcl {

class OutputFolder {
public:
  // Creates `dir` if missing and locks it for this process (flock on DIR/.fdemcl.lock, which
  // the system releases however the process ends, kill -9 included): a second run into the same
  // folder is refused as bad input (`what` names where the folder came from: "--out" or
  // "SCENE: output.dir"). Then removes what a previous run left there (histories, summary,
  // fragments, state, frames), so that a run that stops early leaves only its own outputs.
  OutputFolder(const std::filesystem::path& dir, const std::string& what);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

private:
  int lock_ = -1;
};

} // namespace fdemcl
