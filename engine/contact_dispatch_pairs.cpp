// The force pass's switch on the law for the particle-pair ranges: the scalar
// kernels of every law of kLawSpecs (plain and audited) are instantiated
// here, one translation unit per contact kind so that none takes long to
// compile (contact_kernels.hpp declares it).
#include "contact_kernels.hpp"

namespace grist {

RangeResult dispatch_pair_range(LawId law, const KernelContext& ctx, PairContacts& C,
                                std::uint32_t lo, std::uint32_t hi, Vec3* force, Vec3* torque,
                                bool audit) {
    return with_law(law, [&]<class Law>() {
        return audit ? pair_range<Law, true>(ctx, C, lo, hi, force, torque)
                     : pair_range<Law>(ctx, C, lo, hi, force, torque);
    });
}

}  // namespace grist
