#include "atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;

void write_atomically(const fs::path& file, const std::function<void(const fs::path& tmp)>& write) {
  if (file.filename().empty())
    throw std::invalid_argument(fmt::format("'{}': not a file name", file.string()));
  const fs::path parent = file.parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  // Same folder as the target so rename(2) stays on one file system and is atomic; the pid keeps
  // two runs writing into the same folder from clobbering each other's temporary.
  const fs::path tmp =
      parent / fmt::format(".{}.tmp{}", file.filename().string(), static_cast<long>(::getpid()));
  try {
    write(tmp);
    // every output has content: an empty file is a write that failed without saying so
    std::error_code error;
    if (fs::file_size(tmp, error) == 0 || error)
      throw std::runtime_error(
          fmt::format("{}: nothing was written (is the disk full?)", file.string()));
    fs::rename(tmp, file);
  } catch (...) {
    std::error_code ignored; // the original error is the one worth reporting
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_text_atomically(const fs::path& file, std::string_view text) {
  write_atomically(file, [&](const fs::path& tmp) {
    TextFile out(tmp, file);
    out.write(text);
    out.close();
  });
}

TextFile::TextFile(const fs::path& tmp, const fs::path& file)
    : tmp_(tmp), file_(file), out_(tmp, std::ios::binary) {
  if (!out_) throw std::runtime_error(fmt::format("{}: cannot open for writing", file_.string()));
}

void TextFile::write(std::string_view text) {
  out_.write(text.data(), std::streamsize(text.size()));
  bytes_ += text.size();
}

void TextFile::close() {
  errno = 0;
  out_.close();
  if (!out_)
    throw std::runtime_error(fmt::format("{}: write failed{}", file_.string(),
                                         errno ? std::string(": ") + std::strerror(errno)
                                               : std::string(" (is the disk full?)")));
  std::error_code error;
  const auto size = fs::file_size(tmp_, error);
  if (error || size != bytes_)
    throw std::runtime_error(fmt::format("{}: {} bytes written, {} on disk (is the disk full?)",
                                         file_.string(), bytes_, error ? 0 : size));
}

} // namespace fdemcl
