// --set overrides (DESIGN.md "Command line"): "dotted.key=value" edits of the scene's TOML tree,
// and --unset removals of a key, made before validation so an edited scene is checked exactly
// like the same scene written in the file.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace fdemcl {

// Applies one "dotted.key=value" (array items by index: "joint.0.kn=5e8"). Missing tables on the
// way are created, so a new section may be set whole. Throws InputError with "--set" as the file.
void apply_override(toml::table& root, const std::string& text);

// Removes one dotted key, or one item of an array ("joint_set.1": the later items move up), for
// --unset: the same scene without a section or a set. Throws InputError with "--unset" as the
// file when the key is not there.
void remove_key(toml::table& root, const std::string& key);

} // namespace fdemcl
