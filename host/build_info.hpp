// What the build knows of its source: the git commit (cmake/build_info.cmake writes it into the
// build folder at every build, so it follows commits without a new configure).
#pragma once

namespace fdemcl {

// `git describe --always --dirty` of the source tree at build time, or "unknown" outside git.
const char* build_commit();

} // namespace fdemcl
