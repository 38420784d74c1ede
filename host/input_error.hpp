// Bad input: the one error type for everything a user wrote (scene, mesh, command line).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace fdemcl {

// Bad input (scene, mesh, command line). main turns it into exit code 2. The message names the
// file, the key and what was expected: "cases/x/scene.toml: material.0.poisson: expected a
// number in (-1, 0.5), got 0.7".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws InputError with "FILE: KEY: WHAT".
[[noreturn]] inline void input_error(const std::filesystem::path& file, const std::string& key,
                                     const std::string& what) {
  throw InputError(file.string() + ": " + key + ": " + what);
}

} // namespace fdemcl
