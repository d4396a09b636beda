#include "Blend.h"

namespace fovea {

const char* blendName(Blend blend) {
    switch (blend) {
    case Blend::Mip:
        return "mip";
    case Blend::MinIp:
        return "minip";
    case Blend::Average:
        return "average";
    case Blend::Composite:
        break;
    }
    return "composite";
}

std::optional<Blend> blendFromName(std::string_view name) {
    for (Blend b : {Blend::Composite, Blend::Mip, Blend::MinIp, Blend::Average})
        if (name == blendName(b))
            return b;
    return std::nullopt;
}

} // namespace fovea
