// --set overrides (DESIGN.md "Command line"): "dotted.key=value" edits of the scene's TOML tree,
// made before validation so an override is checked exactly like the same value written in the
// file.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace fdemcl {

// Applies one "dotted.key=value" (array items by index: "joint.0.kn=5e8"). Missing tables on the
// way are created, so a new section may be set whole. Throws InputError with "--set" as the file.
void apply_override(toml::table& root, const std::string& text);

} // namespace fdemcl
