#pragma once

// The march's instantiations, one translation unit per lane type, each
// compiled for its own instruction set (KernelScalar.cpp, KernelAvx2.cpp,
// KernelAvx512.cpp): the rest of the build stays portable, and a wide
// kernel is entered only after cpuHasKernel says the CPU runs it.
#include "MarchKernel.h"
#include "RayMarch.h"

namespace fovea {

// How many rays a kernel marches at once.
constexpr int kernelLanes(MarchKernel kernel) {
    return kernel == MarchKernel::Avx512 ? 16 : kernel == MarchKernel::Avx2 ? 8 : 1;
}

// kernelLanes(kernel) rays at once: out[i] is what marchScalar gives for
// rays[i]. Wide kernels only where cpuHasKernel and packetKernelFits(c).
void marchPacket(MarchKernel kernel, const MarchContext& c, const IndexRay* rays, Rgba* out,
                 MarchCounters& counters);

namespace kernels {
void marchAvx2(const MarchContext& c, const IndexRay* rays, Rgba* out, MarchCounters& counters);
void marchAvx512(const MarchContext& c, const IndexRay* rays, Rgba* out, MarchCounters& counters);
} // namespace kernels

} // namespace fovea
