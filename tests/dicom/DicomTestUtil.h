#pragma once
// Helpers shared by the DICOM test suites: a small test volume and
// comparisons of volumes voxel for voxel.
#include "Phantom.h"
#include "Volume.h"

#include <QTest>

#include <algorithm>
#include <cmath>

namespace fovea::test {

// The tiny phantom, cut to a few slices so that suites stay fast under ASan.
inline Volume smallPhantom(int64_t slices = 64) {
    static const Volume tiny = makePhantom(PhantomSize::Tiny);
    Volume v(Dims{tiny.dims().x, tiny.dims().y, slices});
    std::copy(tiny.data(), tiny.data() + v.voxelCount(), v.data());
    v.spacing = tiny.spacing;
    v.origin = tiny.origin;
    v.direction = tiny.direction;
    v.valueMap = tiny.valueMap;
    return v;
}

// An MR-like volume cut from the small phantom: 16-bit scanner words
// w = clamp((HU + 1000) x 30, 0, 65535), above 32767 in bone, with data
// values slope x w + intercept (stored as w - 32768 under the matching map).
inline Volume mrPhantom(int64_t slices = 16, double slope = 1.0, double intercept = 0.0) {
    Volume v = smallPhantom(slices);
    for (int64_t i = 0; i < v.voxelCount(); ++i) {
        const double word = std::clamp((v.valueMap.toValue(v.data()[i]) + 1000.0) * 30.0, 0.0, 65535.0);
        v.data()[i] = int16_t(word - 32768.0);
    }
    v.valueMap = {slope, intercept + slope * 32768.0};
    return v;
}

struct ValueStats {
    double min = 0, max = 0, mean = 0;
};

// Min, max and mean of the mapped values.
inline ValueStats mappedStats(const Volume& v) {
    ValueStats s{1e300, -1e300, 0};
    double sum = 0;
    for (int64_t i = 0; i < v.voxelCount(); ++i) {
        const double value = v.valueMap.toValue(v.data()[i]);
        s.min = std::min(s.min, value);
        s.max = std::max(s.max, value);
        sum += value;
    }
    s.mean = sum / double(v.voxelCount());
    return s;
}

inline bool near(Vec3 a, Vec3 b, double tolerance = 1e-6) { return norm(a - b) <= tolerance; }

inline bool nearMatrix(const Mat3& a, const Mat3& b, double tolerance = 1e-6) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (std::abs(a.m[r][c] - b.m[r][c]) > tolerance)
                return false;
    return true;
}

// Number of voxels whose mapped values differ.
inline int64_t mappedDifferences(const Volume& a, const Volume& b) {
    if (a.dims() != b.dims())
        return -1;
    int64_t differ = 0;
    for (int64_t i = 0; i < a.voxelCount(); ++i)
        differ += a.valueMap.toValue(a.data()[i]) != b.valueMap.toValue(b.data()[i]) ? 1 : 0;
    return differ;
}

} // namespace fovea::test
