#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace fovea {

// The CPU pass's kernels: the one march (render/march/) instantiated over
// a lane type each. All give the same bytes; they differ only in how many
// rays they march at once.
enum class MarchKernel {
    Scalar, // one ray at a time: the readable statement of the model
    Avx2,   // eight rays, where the CPU has AVX2
    Avx512, // sixteen rays, where the CPU has AVX-512 F, BW, DQ and VL
};

const char* kernelName(MarchKernel kernel);
// "scalar", "avx2", "avx512"; nothing for any other name.
std::optional<MarchKernel> kernelFromName(std::string_view name);
// Whether this CPU can run `kernel` (CPUID).
bool cpuHasKernel(MarchKernel kernel);
// The kernels this CPU can run, scalar first.
std::vector<MarchKernel> kernelsOfThisCpu();
// The kernel a frame asks for: `requested`, else the FOVEA_KERNEL
// environment variable (scalar|avx2|avx512), else the fastest this CPU has. One
// the CPU cannot run gives way to the fastest it can (stats say which ran).
MarchKernel chosenKernel(std::optional<MarchKernel> requested);

} // namespace fovea
