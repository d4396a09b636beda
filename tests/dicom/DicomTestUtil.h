#pragma once
// Helpers shared by the DICOM test suites: a small test volume and
// comparisons of volumes voxel for voxel.
#include "Phantom.h"
#include "Volume.h"

#include <QTest>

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
