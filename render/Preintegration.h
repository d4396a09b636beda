#pragma once

// Pre-integrated classification (Engel, Kraus & Ertl 2001): a ray segment
// between two samples is classified by its front and back values from a
// table that holds the segment's exact emission-absorption integral for a
// value varying linearly between them, so a steep transfer function crossed
// between two samples is neither missed nor aliased. docs/DESIGN.md,
// "Pre-integrated classification", states the model and its error.

#include "ClassificationTable.h"

#include <cstdint>
#include <vector>

namespace fovea {

enum class Classification {
    Post,          // each sample classified by its own value (the 1-D table)
    Preintegrated, // each segment by its two end values (this table)
};

// Classification of the segments from grid value i to grid values j and j + 1
// side by side (premultiplied colour), so one 32-byte load per ray has the
// j interpolation; rows i and i + 1 give the bilinear read.
struct alignas(32) PreintegratedPair {
    float a0, a1, r0, r1, g0, g1, b0, b1;
};

// The bilinear read of a segment table's pairs (rows of points - 1) for
// stored values front -> back: the float operations both CPU kernels use.
ClassifiedSample readSegment(const PreintegratedPair* pairs, int points, float inverseBin, float storedMin,
                             float front, float back);

class PreintegrationTable {
  public:
    // Bins (grid steps) per axis at most; a smaller stored range gets one per
    // stored value (tst_preintegration and the README's "Pre-integration"
    // table measure the error against size).
    static constexpr int DefaultBins = 512;

    // Stored units between grid points for a table of `values` stored values.
    static int binWidthFor(int values, int maxBins = DefaultBins);

    PreintegrationTable() = default;
    // For segments of `ratio` = length / opacity unit distance, from the
    // per-stored-value table; `threads` as runInterleavedRows (0: all cores).
    PreintegrationTable(const ClassificationTable& table, double ratio, int maxBins = DefaultBins,
                        int threads = 0);

    double ratio() const { return m_ratio; }
    int gridPoints() const { return m_points; }
    // Stored units between grid points (an integer, so that grid points are stored values).
    int binWidth() const { return m_bin; }
    int storedMin() const { return m_storedMin; }
    // Row i holds gridPoints() - 1 pairs, j = 0 .. gridPoints() - 2.
    const std::vector<PreintegratedPair>& pairs() const { return m_pairs; }
    // Entry (front i, back j), premultiplied colour: for the GL texture and tests.
    ClassifiedSample entry(int front, int back) const;
    // The segment from stored value `front` to `back`, bilinear in the grid,
    // in the kernels' float operations (premultiplied colour).
    ClassifiedSample lookup(float front, float back) const;

  private:
    double m_ratio = 0;
    int m_points = 0, m_bin = 1, m_storedMin = 0;
    std::vector<ClassifiedSample> m_entries; // points x points, row = front
    std::vector<PreintegratedPair> m_pairs;
};

} // namespace fovea
