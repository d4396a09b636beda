#pragma once

#include <cmath>

namespace fovea {

// Opacity of a step of `ratio` = dt / opacity_unit_distance for a TF opacity
// `a` given per unit distance: 1 - (1 - a)^ratio, in a form that stays exact
// for a -> 0, a -> 1 and any ratio.
template <typename T> T correctedOpacity(T a, T ratio) {
    if (a <= T(0))
        return T(0);
    if (a >= T(1))
        return T(1);
    return -std::expm1(ratio * std::log1p(-a));
}

} // namespace fovea
