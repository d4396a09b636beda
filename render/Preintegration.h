#pragma once

// Pre-integrated classification (Engel, Kraus & Ertl 2001), refined: a
// table holds the exact emission-absorption integral of a sub-segment whose
// value runs linearly between its two ends, and flags the step segments
// across which the TF changes enough to be split into such sub-segments at
// the field's own values. docs/DESIGN.md, "Pre-integrated classification",
// states the model, why it is refined, and its error.

#include "ClassificationTable.h"

#include <array>
#include <cstdint>
#include <vector>

namespace fovea {

enum class Classification {
    Post,          // each sample classified by its own value (the 1-D table)
    Preintegrated, // segments across a TF change refined into sub-segments classified by this table
};

// The bilinear read of a segment table's entries (points x points, row =
// front grid value) for stored values front -> back: the float operations
// both CPU kernels use. Entries (i, j) and (i, j + 1) lie side by side, so
// one 32-byte load per ray and row has the j interpolation.
ClassifiedSample readSegment(const ClassifiedSample* entries, int points, float inverseBin, float storedMin,
                             float front, float back);
// The cell (front bin i, back bin j) of a grid of `points` per axis for
// stored values front -> back: its index i * (points - 1) + j, as the
// refine flags are stored (PreintegrationTable::refineFlags).
int64_t segmentCell(int points, float inverseBin, float storedMin, float front, float back);

class PreintegrationTable {
  public:
    // Bins (grid steps) per axis at most; a smaller stored range gets one per
    // stored value (tst_preintegration and the README's "Pre-integration"
    // table measure the error against size).
    static constexpr int DefaultBins = 512;
    // A step's segment is refined (docs/DESIGN.md, "Pre-integrated
    // classification") where the range of its end values, widened by a bin
    // either side, spans a change of the step's opacity or premultiplied
    // colour larger than the threshold: it is split into RefineSteps
    // sub-segments at the field's own values, which this table classifies.
    // Four sub-segments measured 35.5 dB along the same rays on steep, three
    // 35.3, two 34.3: three, for two thirds of four's extra reads.
    static constexpr float DefaultRefineThreshold = 0.1f;
    // The refine flags' own grid, finer than the table's: a flag spans its
    // cell widened by one of these bins, so coarse table bins would refine
    // far more than the TF asks.
    static constexpr int RefineBins = 512;
    static constexpr int RefineSteps = 3;

    // Stored units between grid points for a table of `values` stored values.
    static int binWidthFor(int values, int maxBins = DefaultBins);

    PreintegrationTable() = default;
    // For steps of `stepRatio` = step / opacity unit distance: the entries
    // are sub-segments of ratio() = stepRatio / RefineSteps; the refine
    // flags are for whole steps. `threads` as runInterleavedRows (0: all
    // cores). A threshold of 1 or more refines nothing.
    PreintegrationTable(const ClassificationTable& table, double stepRatio, int maxBins = DefaultBins,
                        int threads = 0, float refineThreshold = DefaultRefineThreshold);

    double stepRatio() const { return m_stepRatio; }
    // A sub-segment's length / opacity unit distance: what the entries hold.
    double ratio() const { return m_ratio; }
    int gridPoints() const { return m_points; }
    // Stored units between grid points (an integer, so that grid points are stored values).
    int binWidth() const { return m_bin; }
    int storedMin() const { return m_storedMin; }
    // gridPoints() x gridPoints(), row = front grid value, premultiplied
    // colour: what the kernels read (readSegment) and the GL texture holds.
    // At 512 bins 4 MiB; an earlier copy as pairs (j and j + 1 in one
    // entry) doubled that for no measurable speed.
    const std::vector<ClassifiedSample>& entries() const { return m_entries; }
    // Entry (front i, back j).
    ClassifiedSample entry(int front, int back) const;
    // The segment from stored value `front` to `back`, bilinear in the grid,
    // in the kernels' float operations (premultiplied colour).
    ClassifiedSample lookup(float front, float back) const;
    float refineThreshold() const { return m_refineThreshold; }
    // Per cell of the flags' grid (as segmentCell indexes it with
    // refinePoints() and refineBinWidth()): 1 where a step's segment
    // read there is refined. The TF, corrected for stepRatio(), changes by
    // more than refineThreshold() (in opacity or a premultiplied colour
    // channel) over the values from one bin below the cell's lower bin to
    // one bin above its upper one.
    const std::vector<uint8_t>& refineFlags() const { return m_refine; }
    // The flags' grid: points per axis and stored units per bin.
    int refinePoints() const { return m_refinePoints; }
    int refineBinWidth() const { return m_refineBin; }
    bool refines(float front, float back) const;
    // Runs of the flags' bins [first, last] with no flag for any pair of
    // bins within: the widest MaxFlatRuns, in order. A flag is zero over
    // every sub-range of a range without one, so a segment whose end bins
    // lie in one run is flat without reading its flag; the packet kernel
    // tests the runs in registers before it gathers flags.
    static constexpr int MaxFlatRuns = 8;
    const std::vector<std::array<int, 2>>& flatRuns() const { return m_flatRuns; }

  private:
    void buildRefineFlags(const std::vector<ClassifiedSample>& fine);
    void findFlatRuns();

    double m_stepRatio = 0, m_ratio = 0;
    float m_refineThreshold = DefaultRefineThreshold;
    int m_points = 0, m_bin = 1, m_storedMin = 0;
    int m_refinePoints = 0, m_refineBin = 1;
    std::vector<uint8_t> m_refine;
    std::vector<std::array<int, 2>> m_flatRuns;
    std::vector<ClassifiedSample> m_entries; // points x points, row = front
};

} // namespace fovea
