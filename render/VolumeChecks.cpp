#include "VolumeChecks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fovea {
namespace {

const char* const AxisNames[3] = {"i", "j", "k"};

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string vectorText(Vec3 v) {
    return "(" + number(v.x) + ", " + number(v.y) + ", " + number(v.z) + ")";
}

void setColumn(Mat3& m, int c, Vec3 v) {
    for (int r = 0; r < 3; ++r)
        m.m[r][c] = v[r];
}

void checkSpacing(Vec3& spacing, Mat3& direction, std::vector<std::string>& warnings) {
    for (int axis = 0; axis < 3; ++axis) {
        const double s = spacing[axis];
        const std::string name =
            std::string("spacing along ") + AxisNames[axis] + " (" + number(s) + " mm)";
        if (!std::isfinite(s) || s == 0)
            throw InputError(name + " must be a finite, non-zero length");
        if (s < 0) {
            spacing[axis] = -s;
            setColumn(direction, axis, -direction.column(axis));
            warnings.push_back(name + " is negative: used " + number(-s) +
                               " mm and flipped that axis");
        }
        const double magnitude = std::abs(s);
        if (magnitude < MinSpacingMm || magnitude > MaxSpacingMm)
            throw InputError(name + " is outside " + number(MinSpacingMm) + " .. " +
                             number(MaxSpacingMm) + " mm");
    }
}

// Largest departure of the columns from unit length and mutual orthogonality.
double orthonormalError(const Mat3& d) {
    double error = 0;
    for (int c = 0; c < 3; ++c) {
        error = std::max(error, std::abs(1.0 - norm(d.column(c))));
        for (int o = c + 1; o < 3; ++o)
            error = std::max(error, std::abs(dot(d.column(c), d.column(o))));
    }
    return error;
}

// Gram-Schmidt in axis order: i keeps its direction, j and k move the least.
// It keeps the handedness, which within the tolerance cannot flip.
void orthonormalise(Mat3& d) {
    const Vec3 i = normalized(d.column(0));
    const Vec3 j = normalized(d.column(1) - dot(d.column(1), i) * i);
    const Vec3 k0 = d.column(2);
    const Vec3 k = normalized(k0 - dot(k0, i) * i - dot(k0, j) * j);
    setColumn(d, 0, i);
    setColumn(d, 1, j);
    setColumn(d, 2, k);
}

void checkDirection(Mat3& d) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(d.m[r][c]))
                throw InputError("the direction matrix holds NaN or infinite values");
    // NaN-safe: a NaN error fails the comparison and is refused.
    const double error = orthonormalError(d);
    if (!(error <= OrthonormalTolerance))
        throw InputError("the direction matrix is not orthonormal (columns " +
                         vectorText(d.column(0)) + ", " + vectorText(d.column(1)) + ", " +
                         vectorText(d.column(2)) + ", off by " + number(error) + ", tolerance " +
                         number(OrthonormalTolerance) + ")");
    // Exactly written matrices stay bit for bit what the file said.
    if (error > 1e-12)
        orthonormalise(d);
}

bool withinBound(Vec3 p) {
    for (int a = 0; a < 3; ++a)
        if (!(std::abs(p[a]) <= MaxCoordinateMm))
            return false;
    return true;
}

void checkExtent(Dims n, Vec3 spacing, Vec3 origin, const Mat3& direction) {
    if (!withinBound(origin))
        throw InputError("the origin " + vectorText(origin) + " is not within " +
                         number(MaxCoordinateMm) + " mm of the patient-space origin");
    for (int corner = 1; corner < 8; ++corner) {
        const Vec3 ijk{(corner & 1) ? double(n.x - 1) : 0.0, (corner & 2) ? double(n.y - 1) : 0.0,
                       (corner & 4) ? double(n.z - 1) : 0.0};
        const Vec3 p = origin + direction * Vec3{ijk.x * spacing.x, ijk.y * spacing.y, ijk.z * spacing.z};
        if (!withinBound(p))
            throw InputError("the volume reaches " + vectorText(p) + ", beyond " +
                             number(MaxCoordinateMm) + " mm from the patient-space origin");
    }
}

void checkValueMap(const ValueMap& map) {
    const bool finite = std::isfinite(map.scale) && std::isfinite(map.offset) && map.scale != 0 &&
                        std::isfinite(map.toValue(-32768.0)) && std::isfinite(map.toValue(32767.0));
    if (!finite)
        throw InputError("the value map (value = " + number(map.scale) + " * stored + " +
                         number(map.offset) + ") is not finite over the stored range");
}

} // namespace

void checkGridGeometry(Dims dims, Vec3& spacing, Vec3 origin, Mat3& direction, std::vector<std::string>& warnings) {
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("the volume has no voxels");
    checkDirection(direction);
    checkSpacing(spacing, direction, warnings);
    checkExtent(dims, spacing, origin, direction);
}

void checkVolumeGeometry(Volume& volume, std::vector<std::string>& warnings) {
    if (volume.isEmpty())
        throw InputError("the volume has no voxels");
    checkGridGeometry(volume.dims(), volume.spacing, volume.origin, volume.direction, warnings);
    checkValueMap(volume.valueMap);
}

} // namespace fovea
