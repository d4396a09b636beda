#include "Preintegration.h"

#include "OpacityCorrection.h"
#include "ParallelRows.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace fovea {
namespace {

// A segment's (or a part's) opacity and premultiplied colour, in doubles.
struct Part {
    double a = 0, r = 0, g = 0, b = 0;
};

// `front` seen in front of `back`.
Part over(const Part& front, const Part& back) {
    const double rest = 1.0 - front.a;
    return {front.a + rest * back.a, front.r + rest * back.r, front.g + rest * back.g, front.b + rest * back.b};
}

// The optical depth, per opacity unit distance, of a stored-value step over
// which the TF opacity a runs linearly from a0 to a1: the integral of
// -ln(1 - a) over the step, exact (with u = 1 - a: (f(u1) - f(u0)) / (u0 - u1),
// f(u) = u ln u - u), infinite only when a is 1 at both ends.
double stepDepth(double a0, double a1) {
    const double u0 = 1.0 - std::clamp(a0, 0.0, 1.0), u1 = 1.0 - std::clamp(a1, 0.0, 1.0);
    auto f = [](double u) { return u > 0.0 ? u * std::log(u) - u : 0.0; };
    if (std::abs(u0 - u1) < 1e-9) {
        const double u = 0.5 * (u0 + u1);
        return u > 0.0 ? -std::log(u) : std::numeric_limits<double>::infinity();
    }
    return (f(u1) - f(u0)) / (u0 - u1);
}

} // namespace

int PreintegrationTable::binWidthFor(int values, int maxBins) {
    const int steps = std::max(values, 2) - 1, bins = std::clamp(maxBins, 1, steps);
    return (steps + bins - 1) / bins;
}

PreintegrationTable::PreintegrationTable(const ClassificationTable& table, double stepRatio, int maxBins,
                                         int threads, float refineThreshold)
    : m_stepRatio(stepRatio), m_ratio(stepRatio / RefineSteps), m_refineThreshold(refineThreshold),
      m_storedMin(table.storedMin()) {
    const double ratio = m_ratio;
    const std::vector<ClassifiedSample>& fine = table.entries();
    const int values = std::max(table.size(), 2);
    m_bin = binWidthFor(values, maxBins);
    m_points = (values - 1 + m_bin - 1) / m_bin + 1;
    const int n = m_points, steps = (n - 1) * m_bin;
    // Per stored-value step: depth per unit distance, mean colour. Values
    // past the table (the last bin may overhang) keep its last entry.
    auto at = [&](int s) { return fine[size_t(std::min(s, int(fine.size()) - 1))]; };
    const auto count = static_cast<size_t>(steps);
    std::vector<double> depth(count), red(count), green(count), blue(count);
    for (int s = 0; s < steps; ++s) {
        const ClassifiedSample e0 = at(s), e1 = at(s + 1);
        depth[size_t(s)] = stepDepth(double(e0.opacity), double(e1.opacity));
        red[size_t(s)] = 0.5 * (double(e0.r) + double(e1.r));
        green[size_t(s)] = 0.5 * (double(e0.g) + double(e1.g));
        blue[size_t(s)] = 0.5 * (double(e0.b) + double(e1.b));
    }
    m_entries.assign(size_t(n) * size_t(n), {});
    auto put = [&](int front, int back, const Part& p) {
        m_entries[size_t(front) * size_t(n) + size_t(back)] = {float(p.a), float(p.r), float(p.g), float(p.b)};
    };
    for (int i = 0; i < n; ++i) { // a segment of one value: the post-classified sample
        const ClassifiedSample e = at(i * m_bin);
        const double a = correctedOpacity(double(e.opacity), ratio);
        put(i, i, {a, a * double(e.r), a * double(e.g), a * double(e.b)});
    }
    // Segments spanning `span` bins: every stored-value step in them is
    // crossed at depth ratio / (span * bin), so each bin is a fixed part,
    // composited in either direction; the segments are sliding windows of
    // `span` parts, read from prefix and suffix composites of blocks of
    // `span` bins (two parts per window, O(n) per span).
    runInterleavedRows(
        n - 1, threads,
        [&](int row) {
            const int span = row + 1, bins = n - 1;
            const double density = ratio / (double(span) * m_bin);
            const auto binCount = static_cast<size_t>(bins);
            std::vector<Part> parts(count), up(binCount), down(binCount);
            for (int step = 0; step < steps; ++step) {
                const double a = -std::expm1(-density * depth[size_t(step)]);
                parts[size_t(step)] = {a, a * red[size_t(step)], a * green[size_t(step)], a * blue[size_t(step)]};
            }
            for (int b = 0; b < bins; ++b) {
                const Part* first = &parts[size_t(b) * size_t(m_bin)];
                Part ascending = first[0], descending = first[m_bin - 1];
                for (int s = 1; s < m_bin; ++s) {
                    ascending = over(ascending, first[s]);
                    descending = over(descending, first[m_bin - 1 - s]);
                }
                up[size_t(b)] = ascending;
                down[size_t(b)] = descending;
            }
            // Within each block of `span` bins: composites from its start to b
            // and from b to its end, in each direction.
            std::vector<Part> upToB(binCount), upFromB(binCount), downToB(binCount), downFromB(binCount);
            for (int start = 0; start < bins; start += span) {
                const int end = std::min(start + span, bins) - 1;
                for (int b = start; b <= end; ++b) {
                    upToB[size_t(b)] = b == start ? up[size_t(b)] : over(upToB[size_t(b - 1)], up[size_t(b)]);
                    downToB[size_t(b)] = b == start ? down[size_t(b)] : over(down[size_t(b)], downToB[size_t(b - 1)]);
                }
                for (int b = end; b >= start; --b) {
                    upFromB[size_t(b)] = b == end ? up[size_t(b)] : over(up[size_t(b)], upFromB[size_t(b + 1)]);
                    downFromB[size_t(b)] = b == end ? down[size_t(b)] : over(downFromB[size_t(b + 1)], down[size_t(b)]);
                }
            }
            for (int i = 0; i + span <= bins; ++i) {
                const int last = i + span - 1;
                const bool whole = i % span == 0;
                put(i, i + span, whole ? upFromB[size_t(i)] : over(upFromB[size_t(i)], upToB[size_t(last)]));
                put(i + span, i, whole ? downToB[size_t(last)] : over(downToB[size_t(last)], downFromB[size_t(i)]));
            }
        },
        nullptr, 1);
    buildRefineFlags(fine);
}

void PreintegrationTable::buildRefineFlags(const std::vector<ClassifiedSample>& fine) {
    m_refineBin = binWidthFor(int(fine.size()), RefineBins);
    m_refinePoints = (std::max(int(fine.size()), 2) - 1 + m_refineBin - 1) / m_refineBin + 1;
    const int bins = m_refinePoints - 1;
    const auto binCount = static_cast<size_t>(bins);
    // Per bin, the least and greatest step opacity and premultiplied colour
    // over its stored values (both grid points included).
    std::vector<std::array<float, 4>> low(binCount), high(binCount);
    for (int b = 0; b < bins; ++b) {
        std::array<float, 4> lo{1, 1, 1, 1}, hi{0, 0, 0, 0};
        for (int s = b * m_refineBin; s <= (b + 1) * m_refineBin; ++s) {
            const ClassifiedSample e = fine[size_t(std::min(s, int(fine.size()) - 1))];
            const double a = correctedOpacity(double(e.opacity), m_stepRatio);
            const std::array<float, 4> x{float(a), float(a * double(e.r)), float(a * double(e.g)), float(a * double(e.b))};
            for (int ch = 0; ch < 4; ++ch) {
                lo[size_t(ch)] = std::min(lo[size_t(ch)], x[size_t(ch)]);
                hi[size_t(ch)] = std::max(hi[size_t(ch)], x[size_t(ch)]);
            }
        }
        low[size_t(b)] = lo;
        high[size_t(b)] = hi;
    }
    // changes[lo * bins + hi]: whether bins lo..hi span more than the threshold.
    std::vector<uint8_t> changes(binCount * binCount, 0);
    for (int lo = 0; lo < bins; ++lo) {
        std::array<float, 4> least = low[size_t(lo)], most = high[size_t(lo)];
        for (int hi = lo; hi < bins; ++hi) {
            float spread = 0;
            for (size_t ch = 0; ch < 4; ++ch) {
                least[ch] = std::min(least[ch], low[size_t(hi)][ch]);
                most[ch] = std::max(most[ch], high[size_t(hi)][ch]);
                spread = std::max(spread, most[ch] - least[ch]);
            }
            changes[size_t(lo) * binCount + size_t(hi)] = spread > m_refineThreshold ? 1 : 0;
        }
    }
    m_refine.assign(binCount * binCount + 3, 0); // padded for the packet kernel's 4-byte gathers
    for (int i = 0; i < bins; ++i)
        for (int j = 0; j < bins; ++j) {
            const int lo = std::max(std::min(i, j) - 1, 0), hi = std::min(std::max(i, j) + 1, bins - 1);
            m_refine[size_t(i) * binCount + size_t(j)] = changes[size_t(lo) * binCount + size_t(hi)];
        }
    findFlatRuns();
}

void PreintegrationTable::findFlatRuns() {
    const int bins = m_refinePoints - 1;
    auto flag = [&](int i, int j) { return m_refine[size_t(i) * size_t(bins) + size_t(j)] != 0; };
    std::vector<std::array<int, 2>> runs;
    for (int first = 0; first < bins;) {
        if (flag(first, first)) {
            ++first;
            continue;
        }
        int last = first;
        while (last + 1 < bins && !flag(first, last + 1))
            ++last;
        runs.push_back({first, last});
        first = last + 1;
    }
    std::stable_sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a[1] - a[0] > b[1] - b[0]; });
    runs.resize(std::min(runs.size(), size_t(MaxFlatRuns)));
    std::sort(runs.begin(), runs.end());
    m_flatRuns = std::move(runs);
}

ClassifiedSample PreintegrationTable::entry(int front, int back) const {
    return m_entries[size_t(front) * size_t(m_points) + size_t(back)];
}

ClassifiedSample readSegment(const ClassifiedSample* entries, int points, float inverseBin, float storedMin,
                             float front, float back) {
    const float uf = std::max(front - storedMin, 0.0f) * inverseBin, ub = std::max(back - storedMin, 0.0f) * inverseBin;
    const int last = points - 2;
    const int i = std::min(int(uf), last), j = std::min(int(ub), last);
    const float wf = uf - float(i), wb = ub - float(j);
    const ClassifiedSample* p0 = entries + int64_t(i) * points + j;
    const ClassifiedSample* p1 = p0 + points;
    auto bilinear = [&](float x00, float x01, float x10, float x11) {
        const float x0 = x00 + wb * (x01 - x00), x1 = x10 + wb * (x11 - x10);
        return x0 + wf * (x1 - x0);
    };
    return {bilinear(p0[0].opacity, p0[1].opacity, p1[0].opacity, p1[1].opacity),
            bilinear(p0[0].r, p0[1].r, p1[0].r, p1[1].r), bilinear(p0[0].g, p0[1].g, p1[0].g, p1[1].g),
            bilinear(p0[0].b, p0[1].b, p1[0].b, p1[1].b)};
}

int64_t segmentCell(int points, float inverseBin, float storedMin, float front, float back) {
    const float uf = std::max(front - storedMin, 0.0f) * inverseBin, ub = std::max(back - storedMin, 0.0f) * inverseBin;
    const int last = points - 2;
    return int64_t(std::min(int(uf), last)) * (last + 1) + std::min(int(ub), last);
}

bool PreintegrationTable::refines(float front, float back) const {
    return m_refine[size_t(segmentCell(m_refinePoints, 1.0f / float(m_refineBin), float(m_storedMin), front, back))] !=
           0;
}

ClassifiedSample PreintegrationTable::lookup(float front, float back) const {
    return readSegment(m_entries.data(), m_points, 1.0f / float(m_bin), float(m_storedMin), front, back);
}

} // namespace fovea
