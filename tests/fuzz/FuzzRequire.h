#pragma once
// A fuzz target's own checks on what a parser accepted: a failed one is a
// crash libFuzzer reports, in every build (assert would vanish in release).
#include <cstdlib>

namespace fovea::fuzz {

inline void require(bool condition) {
    if (!condition)
        std::abort();
}

} // namespace fovea::fuzz
