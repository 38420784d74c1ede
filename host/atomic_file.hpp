// The one way results reach the disk (DESIGN.md "Outputs": a crash never leaves a torn file).
// Content goes to a temporary beside the target, which is then renamed over it, so a reader (and
// a run killed half way) only ever sees a complete old file or a complete new one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string_view>

namespace fdemcl {

// Writes `file` by calling `write(tmp)` on a temporary path beside it, then renames tmp to file.
// Creates missing parent folders. An empty temporary is an error: every output has content. On an
// exception the temporary is removed and `file` keeps its previous content.
void write_atomically(const std::filesystem::path& file,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes `text` to `file` atomically (write_atomically + TextFile).
void write_text_atomically(const std::filesystem::path& file, std::string_view text);

// Streams text to the temporary `tmp` of an atomic write, for writers that produce their text in
// pieces; errors name `file`, the path the user knows about.
class TextFile {
public:
  TextFile(const std::filesystem::path& tmp, const std::filesystem::path& file);

  void write(std::string_view text);

  // Close explicitly: a full disk often only shows when the last buffer is flushed. Checks that
  // the file on disk has every byte written.
  void close();

private:
  std::filesystem::path tmp_, file_;
  std::ofstream out_;
  std::uintmax_t bytes_ = 0;
};

} // namespace fdemcl
