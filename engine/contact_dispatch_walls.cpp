// The force pass's switch on the law for the analytic-wall batches: the scalar
// kernels of every law of kLawSpecs (plain and audited) are instantiated
// here, one translation unit per contact kind so that none takes long to
// compile (contact_kernels.hpp declares it).
#include "contact_kernels.hpp"

namespace grist {

double dispatch_wall_batch(LawId law, const KernelContext& ctx, WallContacts& W, std::uint32_t b,
                           std::uint32_t e, bool audit) {
    return with_law(law, [&]<class Law>() {
        return audit ? wall_batch<Law, true>(ctx, W, b, e) : wall_batch<Law>(ctx, W, b, e);
    });
}

}  // namespace grist
