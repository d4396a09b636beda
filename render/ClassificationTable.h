#pragma once

#include "Blend.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <vector>

namespace fovea {

struct ClassifiedSample {
    float opacity, r, g, b;
};

// The lookup table both engines classify through: one entry per integer
// stored value over the volume's stored range, read with linear
// interpolation. Built once per TF change.
class ClassificationTable {
  public:
    ClassificationTable() = default;
    ClassificationTable(const TransferFunction& tf, ValueMap map, int storedMin, int storedMax);

    int storedMin() const { return m_storedMin; }
    int size() const { return int(m_entries.size()); }
    // Opacity per opacity unit distance and colour at each stored value.
    const std::vector<ClassifiedSample>& entries() const { return m_entries; }
    // True when any stored value in [lo, hi] has non-zero opacity.
    bool anyVisible(int storedLo, int storedHi) const;
    // Where a projection's classification stops changing: the stored value
    // from which the entries are all alike to the end (MIP), or up to which
    // they are all alike from the start (MinIP). A ray whose maximum
    // (minimum) gets there classifies alike whatever else it holds.
    int projectionStop(Blend blend) const;
    // Entries with opacity corrected for steps of ratio = dt / unit distance.
    std::vector<ClassifiedSample> forStep(double ratio) const;

  private:
    int m_storedMin = 0;
    std::vector<ClassifiedSample> m_entries;
    std::vector<int> m_visiblePrefix; // count of visible entries before each index
};

} // namespace fovea
