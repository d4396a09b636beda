#include "ClassificationTable.h"

#include "OpacityCorrection.h"

#include <algorithm>

namespace fovea {

ClassificationTable::ClassificationTable(const TransferFunction& tf, ValueMap map, int storedMin,
                                         int storedMax)
    : m_storedMin(storedMin) {
    // Two entries at least, so interpolation always has a neighbour.
    const int count = std::max(storedMax - storedMin + 1, 2);
    m_entries.resize(size_t(count));
    m_visiblePrefix.resize(size_t(count) + 1, 0);
    for (int i = 0; i < count; ++i) {
        const double value = map.toValue(double(storedMin + i));
        const Rgb c = tf.colorAt(value);
        m_entries[size_t(i)] = {float(tf.opacityAt(value)), float(c.r), float(c.g), float(c.b)};
        m_visiblePrefix[size_t(i) + 1] = m_visiblePrefix[size_t(i)] + (m_entries[size_t(i)].opacity > 0);
    }
}

bool ClassificationTable::anyVisible(int storedLo, int storedHi) const {
    const int last = size() - 1;
    const int lo = std::clamp(storedLo - m_storedMin, 0, last);
    const int hi = std::clamp(storedHi - m_storedMin, 0, last);
    return m_visiblePrefix[size_t(hi) + 1] - m_visiblePrefix[size_t(lo)] > 0;
}

std::vector<ClassifiedSample> ClassificationTable::forStep(double ratio) const {
    std::vector<ClassifiedSample> out(m_entries);
    for (auto& e : out)
        e.opacity = float(correctedOpacity(double(e.opacity), ratio));
    return out;
}

int ClassificationTable::projectionStop(Blend blend) const {
    const std::vector<ClassifiedSample>& e = m_entries;
    auto same = [&](size_t a, size_t b) {
        return e[a].opacity == e[b].opacity && e[a].r == e[b].r && e[a].g == e[b].g && e[a].b == e[b].b;
    };
    size_t s = 0;
    if (e.empty())
        return m_storedMin;
    if (blend == Blend::Mip) {
        s = e.size() - 1;
        while (s > 0 && same(s - 1, s))
            --s;
    } else {
        while (s + 1 < e.size() && same(s + 1, s))
            ++s;
    }
    return m_storedMin + int(s);
}

} // namespace fovea
