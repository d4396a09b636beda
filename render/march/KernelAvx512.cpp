// The march on sixteen AVX-512 lanes. AVX-512 code generation (F, BW, DQ,
// VL; no FMA contraction: the project builds in ISO mode) only in this file.
#include "march/KernelTarget.h"
#include "march/Kernels.h"

FOVEA_KERNEL_TARGET_BEGIN("avx512f,avx512bw,avx512dq,avx512vl")

#include "march/Avx512Lanes.h"
#include "march/SegmentMarch.h"

void fovea::kernels::marchAvx512(const MarchContext& c, const IndexRay* rays, Rgba* out,
                                 MarchCounters& counters) {
    march::marchRays<lanes_avx512::Lanes>(c, rays, out, counters);
}

FOVEA_KERNEL_TARGET_END()
