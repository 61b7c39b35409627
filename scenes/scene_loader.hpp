// Reads a YAML scene file into the plain Scene structs of scene_def.hpp and
// validates it completely before anything is simulated. Every problem found is
// collected (with file, line, column and key path) and reported together in
// one SceneError, so a user fixes a scene in one pass instead of one error per
// run. docs/scene-format.md documents the format and the messages.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "scene_def.hpp"

namespace grist::scene {

// One problem in a scene. where.line and where.column are 1-based; line 0
// means "not from a file line", which is the case for the scene file as a whole
// (it cannot be opened) and for values that came from a --set override, whose
// where.file is "--set".
struct Diagnostic {
    SourceLocation where;
    std::string message;
};

// "FILE:LINE:COL: KEY.PATH: message". Without a key path the "KEY.PATH: " part
// is left out; without a line (line 0) it is "FILE KEY.PATH: message", which
// for overrides reads "--set time.dt: ...".
std::string format_diagnostic(const Diagnostic& d);

// Thrown by load_scene when the scene has any problem; what() lists every
// diagnostic, one formatted line each, in file order (override problems first).
class SceneError : public std::runtime_error {
  public:
    explicit SceneError(std::vector<Diagnostic> all);
    std::vector<Diagnostic> diagnostics;
};

// Reads, applies the --set overrides ("key.path=value") to the YAML tree, then
// validates and converts. Throws SceneError listing every problem found.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// As load_scene, for scene text that is already in memory. `path` names the
// text in diagnostics and is the base for relative file paths (its folder).
Scene parse_scene(const std::string& text, const std::string& path,
                  const std::vector<std::string>& overrides = {});

}  // namespace grist::scene
