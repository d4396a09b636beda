#pragma once

#include <algorithm>
#include <vector>

namespace fovea {

// The median of a sample (0 for none): timings are reported as medians,
// since this machine's single frames drift.
inline double median(std::vector<double> values) {
    if (values.empty())
        return 0;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

} // namespace fovea
