// A run's output folder (DESIGN.md "Outputs", docs/outputs.md "Output folder") as a transaction:
// the run writes into a working folder beside it, DIR.partial, and only a run that completes
// moves its outputs into DIR, in one rename. So DIR holds the whole outputs of one completed run
// or what it held before: a run that fails, is interrupted or is killed leaves DIR untouched and
// its own outputs so far in DIR.partial, where `--resume DIR` finds its checkpoints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace fdemcl {

// DIR.partial: where a run into `dir` works until it completes.
std::filesystem::path staging_folder(const std::filesystem::path& dir);

// Refuses a run into `dir` as bad input when the file system that holds it (or would: the nearest
// folder above that exists) has less free space than the run's outputs need: `need` bytes, of
// what `what_needs` says; `what` names where `dir` came from, as for OutputFolder.
void require_space(const std::filesystem::path& dir, const std::string& what, std::uintmax_t need,
                   const std::string& what_needs);

// The checkpoint a run continues from (--resume, --restart).
struct ContinuedFrom {
  std::filesystem::path file; // the checkpoint file
  int frames = 0;             // frames written up to it: frames/*_NNNN.vtu, NNNN < frames
  int sequence = 0;           // its sequence number
};

class OutputFolder {
public:
  // Claims `dir` for this run and prepares its working folder, DIR.partial; `what` names where
  // the folder came from in messages ("--out" or "SCENE: output.dir"). Refused as bad input: a
  // `dir` that is a file, a working folder that cannot be created or written (a read-only
  // target is found here, before the run), and a folder in use: a run holds a lock on
  // .fdemcl.lock in its working folder and in DIR (flock, which the system releases however the
  // process ends, kill -9 included), so a second run into DIR meanwhile is refused.
  //
  // The working folder then holds nothing of an earlier run: what a previous run left in it
  // (fdemcl's outputs, frames, checkpoints, temporaries of atomic writes) is removed, other files
  // are not. A continuation keeps instead the frames and checkpoints up to its checkpoint: in
  // place when the checkpoint is the working folder's (a run that stopped or was killed), as
  // hard links of DIR's when it is DIR's (a completed run's).
  OutputFolder(const std::filesystem::path& dir, const std::string& what,
               const std::optional<ContinuedFrom>& from = std::nullopt);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where this run writes: DIR.partial.
  const std::filesystem::path& work() const { return work_; }
  // DIR.
  const std::filesystem::path& target() const { return target_; }

  // Moves the completed run's outputs into place: DIR is swapped with the working folder in one
  // rename (renameat2 RENAME_EXCHANGE, or two renames where the file system lacks it), then what
  // the previous run wrote is removed. Files in DIR that no run writes (a user's notes, plots)
  // are carried over into the new DIR.
  void commit();

  // Where the file `p` of the working folder is once committed (paths for summary.json).
  std::filesystem::path committed(const std::filesystem::path& p) const;

private:
  std::filesystem::path target_, work_;
  int work_lock_ = -1, target_lock_ = -1;
};

} // namespace fdemcl
