#include "DicomGeometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace fovea {
namespace {

// Gaps within this share of the spacing count as equal (3D Slicer uses ~1 %).
constexpr double RelativeTolerance = 0.01;
// Positions closer than this along the normal are the same slice.
constexpr double DuplicateToleranceMm = 1e-3;
// Sideways drift per mm of stack above which the stack counts as tilted.
constexpr double TiltToleranceRadians = 1e-4;

std::string mm(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g mm", v);
    return buf;
}

struct Placed {
    double along; // position projected on the normal
    int frame;
};

std::vector<Placed> sortAlongNormal(const StackInput& in, Vec3 normal) {
    std::vector<Placed> placed;
    placed.reserve(in.positions.size());
    for (size_t i = 0; i < in.positions.size(); ++i) {
        // Finite positions can still project to inf or NaN (1e308 on two axes):
        // refused here, before any count is derived from them.
        const double along = dot(in.positions[i], normal);
        if (!std::isfinite(along))
            throw InputError("slice positions project to a non-finite distance along the stack");
        placed.push_back({along, int(i)});
    }
    std::stable_sort(placed.begin(), placed.end(), [](const Placed& a, const Placed& b) { return a.along < b.along; });
    return placed;
}

void dropDuplicates(std::vector<Placed>& placed, std::vector<std::string>& warnings) {
    std::vector<Placed> kept;
    kept.reserve(placed.size());
    int duplicates = 0;
    for (const Placed& p : placed) {
        if (!kept.empty() && p.along - kept.back().along < DuplicateToleranceMm) {
            ++duplicates;
            // Keep the earliest frame in input order (InstanceNumber order).
            if (p.frame < kept.back().frame)
                kept.back() = p;
            continue;
        }
        kept.push_back(p);
    }
    if (duplicates > 0)
        warnings.push_back(std::to_string(duplicates) + " slice(s) duplicate another slice's position; "
                           "kept the first by InstanceNumber at each position");
    placed = std::move(kept);
}

double medianGap(const std::vector<Placed>& placed) {
    std::vector<double> gaps;
    for (size_t i = 1; i < placed.size(); ++i)
        gaps.push_back(placed[i].along - placed[i - 1].along);
    std::nth_element(gaps.begin(), gaps.begin() + std::ptrdiff_t(gaps.size() / 2), gaps.end());
    return gaps[gaps.size() / 2];
}

// Multiple of `spacing` a gap is, or 0 when it is not a whole multiple.
int wholeMultiple(double gap, double spacing) {
    const double m = std::round(gap / spacing);
    return m >= 1 && std::abs(gap - m * spacing) <= RelativeTolerance * spacing ? int(m) : 0;
}

void checkTilt(const StackInput& in, const std::vector<Placed>& placed, Vec3 normal,
               std::vector<std::string>& warnings) {
    const Vec3 stack = in.positions[size_t(placed.back().frame)] - in.positions[size_t(placed.front().frame)];
    const double along = dot(stack, normal);
    const double sideways = norm(stack - along * normal);
    const double angle = std::atan2(sideways, std::abs(along));
    if (angle > TiltToleranceRadians) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "gantry tilt of %.2f degrees (slices drift %.3g mm sideways over the stack); "
                      "shown without shear correction", angle * 180.0 / M_PI, sideways);
        warnings.push_back(buf);
    }
}

// Longest run of consecutive gaps that agree with each other.
std::pair<size_t, size_t> longestUniformRun(const std::vector<Placed>& placed) {
    size_t bestFirst = 0, bestLast = 0, first = 0;
    for (size_t i = 1; i < placed.size(); ++i) {
        const double gap = placed[i].along - placed[i - 1].along;
        const double runGap = placed[first + 1].along - placed[first].along;
        if (i > first + 1 && std::abs(gap - runGap) > RelativeTolerance * runGap)
            first = i - 1;
        if (i - first > bestLast - bestFirst) {
            bestFirst = first;
            bestLast = i;
        }
    }
    return {bestFirst, bestLast};
}

void placeSlices(const std::vector<Placed>& placed, double spacing, StackGeometry& g) {
    const double start = placed.front().along;
    const size_t count = size_t(std::lround((placed.back().along - start) / spacing)) + 1;
    g.slices.assign(count, StackSlice{});
    std::vector<int> known;
    for (const Placed& p : placed) {
        const size_t k = size_t(std::lround((p.along - start) / spacing));
        g.slices[k].frame = p.frame;
        known.push_back(int(k));
    }
    for (size_t i = 1; i < known.size(); ++i)
        for (int k = known[i - 1] + 1; k < known[i]; ++k)
            g.slices[size_t(k)] = {-1, known[i - 1], known[i], double(k - known[i - 1]) / (known[i] - known[i - 1])};
}

void fillRegular(std::vector<Placed>& placed, StackGeometry& g) {
    const double spacing = medianGap(placed);
    int missing = 0;
    bool wholeMultiples = spacing > DuplicateToleranceMm;
    double largestDeviation = 0, minGap = 1e300, maxGap = 0;
    for (size_t i = 1; i < placed.size() && spacing > 0; ++i) {
        const double gap = placed[i].along - placed[i - 1].along;
        minGap = std::min(minGap, gap);
        maxGap = std::max(maxGap, gap);
        largestDeviation = std::max(largestDeviation, std::abs(gap - spacing));
        const int m = wholeMultiple(gap, spacing);
        wholeMultiples = wholeMultiples && m >= 1 && m <= MaxFilledGap;
        missing += std::max(m - 1, 0);
    }
    if (wholeMultiples) {
        const double extent = placed.back().along - placed.front().along;
        placeSlices(placed, spacing, g);
        g.spacing.z = extent / double(g.slices.size() - 1); // the mean, as ITK computes it
        if (missing > 0)
            g.warnings.push_back(std::to_string(missing) + " slice(s) missing (largest gap " + mm(maxGap) +
                                 ", spacing " + mm(spacing) + ", largest deviation " + mm(largestDeviation) +
                                 "); filled by linear interpolation between neighbours");
        return;
    }
    const auto [first, last] = longestUniformRun(placed);
    const size_t total = placed.size();
    g.warnings.push_back("non-uniform slice spacing (gaps " + mm(minGap) + " to " + mm(maxGap) +
                         ", largest deviation " + mm(largestDeviation) + " from " + mm(spacing) +
                         "); loaded the longest uniform run: " + std::to_string(last - first + 1) + " of " +
                         std::to_string(total) + " slices");
    placed = std::vector<Placed>(placed.begin() + std::ptrdiff_t(first), placed.begin() + std::ptrdiff_t(last) + 1);
    placeSlices(placed, (placed.back().along - placed.front().along) / double(placed.size() - 1), g);
    g.spacing.z = (placed.back().along - placed.front().along) / double(g.slices.size() - 1);
}

} // namespace

StackGeometry computeStackGeometry(const StackInput& in) {
    if (in.positions.empty())
        throw InputError("the series has no slices");
    StackGeometry g;
    const Vec3 normal = normalized(cross(in.rowDirection, in.columnDirection));
    for (int r = 0; r < 3; ++r) {
        g.direction.m[r][0] = in.rowDirection[r];
        g.direction.m[r][1] = in.columnDirection[r];
        g.direction.m[r][2] = normal[r];
    }
    g.spacing = {in.columnSpacing, in.rowSpacing, in.sliceThickness > 0 ? in.sliceThickness : 1.0};
    if (!std::isfinite(normal.x) || !std::isfinite(normal.y) || !std::isfinite(normal.z))
        throw InputError("the slice orientation has no finite normal");
    std::vector<Placed> placed = sortAlongNormal(in, normal);
    dropDuplicates(placed, g.warnings);
    if (placed.size() == 1) {
        g.warnings.push_back("single slice: the volume is one slice thick");
        g.slices = {StackSlice{placed[0].frame, -1, -1, 0}};
    } else {
        checkTilt(in, placed, normal, g.warnings);
        fillRegular(placed, g);
    }
    // The origin is the first output slice's position; with tilt that is the
    // first slice's own corner, so the stack is shown unsheared from there.
    g.origin = in.positions[size_t(placed.front().frame)];
    g.dims = {in.columns, in.rows, int64_t(g.slices.size())};
    return g;
}

} // namespace fovea
