#include "MarchKernel.h"

#include <cstdio>
#include <cstdlib>

namespace fovea {
namespace {
constexpr MarchKernel AllKernels[] = {MarchKernel::Scalar, MarchKernel::Avx2, MarchKernel::Avx512};
} // namespace

const char* kernelName(MarchKernel kernel) {
    switch (kernel) {
    case MarchKernel::Scalar:
        return "scalar";
    case MarchKernel::Avx2:
        return "avx2";
    case MarchKernel::Avx512:
        return "avx512";
    }
    return "scalar";
}

std::optional<MarchKernel> kernelFromName(std::string_view name) {
    for (MarchKernel k : AllKernels)
        if (name == kernelName(k))
            return k;
    return std::nullopt;
}

bool cpuHasKernel(MarchKernel kernel) {
    switch (kernel) {
    case MarchKernel::Scalar:
        return true;
    case MarchKernel::Avx2:
        return __builtin_cpu_supports("avx2");
    case MarchKernel::Avx512:
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
               __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
    }
    return false;
}

std::vector<MarchKernel> kernelsOfThisCpu() {
    std::vector<MarchKernel> kernels;
    for (MarchKernel k : AllKernels)
        if (cpuHasKernel(k))
            kernels.push_back(k);
    return kernels;
}

namespace {

// FOVEA_KERNEL, read once; an unknown name is reported once and ignored.
std::optional<MarchKernel> environmentKernel() {
    static const std::optional<MarchKernel> kernel = []() -> std::optional<MarchKernel> {
        const char* name = std::getenv("FOVEA_KERNEL");
        if (!name || !*name)
            return std::nullopt;
        const std::optional<MarchKernel> k = kernelFromName(name);
        if (!k)
            std::fprintf(stderr,
                         "FOVEA_KERNEL=%s is not a kernel (scalar, avx2, avx512): ignored\n", name);
        return k;
    }();
    return kernel;
}

} // namespace

MarchKernel chosenKernel(std::optional<MarchKernel> requested) {
    const std::optional<MarchKernel> wanted = requested ? requested : environmentKernel();
    if (wanted && cpuHasKernel(*wanted))
        return *wanted;
    return kernelsOfThisCpu().back();
}

} // namespace fovea
