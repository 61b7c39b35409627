// Versions of the geometry libraries Grist is linked against (FCL, libccd,
// assimp), reported by `grist --version` so a bug report names them.
#pragma once

#include <string>

namespace grist::geometry {

// One line per library, e.g. "FCL 0.7.0".
std::string library_versions();

// Whether libccd was built with double precision (Debian's is): the
// non-spherical contact path relies on it.
bool ccd_uses_double_precision();

}  // namespace grist::geometry
