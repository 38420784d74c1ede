#include "output.hpp"

namespace fdemcl {

void write_summary(const std::filesystem::path& dir, const Json& summary) {
  write_json(dir / "summary.json", summary);
}

} // namespace fdemcl
