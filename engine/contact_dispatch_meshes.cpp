// The force pass's switch on the law for the mesh batches: the scalar
// kernels of every law of kLawSpecs (plain and audited) are instantiated
// here, one translation unit per contact kind so that none takes long to
// compile (contact_kernels.hpp declares it).
#include "contact_kernels.hpp"

namespace grist {

double dispatch_mesh_batch(LawId law, const KernelContext& ctx, MeshContacts& M, std::uint32_t b,
                           std::uint32_t e, bool audit) {
    return with_law(law, [&]<class Law>() {
        return audit ? mesh_batch<Law, true>(ctx, M, b, e) : mesh_batch<Law>(ctx, M, b, e);
    });
}

}  // namespace grist
