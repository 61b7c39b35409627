// Reports the versions of FCL, libccd and assimp; the only translation unit of
// this layer that includes all three, which also proves the build finds them.
#include "library_versions.hpp"

#include <assimp/version.h>
#include <ccd/config.h>
#include <fcl/config.h>

#include <sstream>

namespace grist::geometry {

std::string library_versions() {
    std::ostringstream out;
    out << "FCL " << FCL_VERSION << "\n";
    out << "libccd 2.x (" << (ccd_uses_double_precision() ? "double" : "single") << ")\n";
    out << "assimp " << aiGetVersionMajor() << "." << aiGetVersionMinor() << "."
        << aiGetVersionPatch() << "\n";
    return out.str();
}

bool ccd_uses_double_precision() {
#ifdef CCD_DOUBLE
    return true;
#else
    return false;
#endif
}

}  // namespace grist::geometry
