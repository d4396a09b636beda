#include "FullResolutionCache.h"

#include <algorithm>
#include <cstring>

namespace fovea {
namespace {

struct Span {
    int x0, x1; // [x0, x1)
    friend bool operator==(Span, Span) = default;
};

} // namespace

PixelRect clipToView(PixelRect r, int width, int height) {
    const int x0 = std::clamp(r.x, 0, width), y0 = std::clamp(r.y, 0, height);
    const int x1 = std::clamp(r.x + std::max(r.width, 0), 0, width);
    const int y1 = std::clamp(r.y + std::max(r.height, 0), 0, height);
    return {x0, y0, x1 - x0, y1 - y0};
}

void FullResolutionCache::reset(int width, int height) {
    m_width = std::max(width, 0);
    m_height = std::max(height, 0);
    const size_t pixels = size_t(m_width) * size_t(m_height);
    m_rgba.assign(pixels * 4, 0);
    m_held.assign(pixels, 0);
    m_heldCount = 0;
}

std::vector<PixelRect> FullResolutionCache::missing(PixelRect roi) const {
    const PixelRect r = clipToView(roi, m_width, m_height);
    std::vector<PixelRect> out;
    std::vector<Span> previous, current;
    int runStart = r.y;
    auto flush = [&](int yEnd) {
        for (const Span& s : previous)
            out.push_back({s.x0, runStart, s.x1 - s.x0, yEnd - runStart});
    };
    for (int y = r.y; y < r.y + r.height; ++y) {
        current.clear();
        const uint8_t* row = &m_held[size_t(y) * size_t(m_width)];
        for (int x = r.x; x < r.x + r.width;) {
            if (row[x]) {
                ++x;
                continue;
            }
            const int x0 = x;
            while (x < r.x + r.width && !row[x])
                ++x;
            current.push_back({x0, x});
        }
        if (current != previous) {
            flush(y);
            previous = current;
            runStart = y;
        }
    }
    flush(r.y + r.height);
    return out;
}

void FullResolutionCache::store(const uint8_t* rgba, int64_t strideBytes, PixelRect rect) {
    const PixelRect r = clipToView(rect, m_width, m_height);
    for (int y = r.y; y < r.y + r.height; ++y) {
        const size_t offset = size_t(y) * size_t(m_width) + size_t(r.x);
        std::memcpy(&m_rgba[offset * 4], rgba + int64_t(y) * strideBytes + int64_t(r.x) * 4, size_t(r.width) * 4);
        uint8_t* held = &m_held[offset];
        m_heldCount += std::count(held, held + r.width, uint8_t(0));
        std::fill(held, held + r.width, uint8_t(1));
    }
}

void FullResolutionCache::forget(PixelRect rect) {
    const PixelRect r = clipToView(rect, m_width, m_height);
    for (int y = r.y; y < r.y + r.height; ++y) {
        uint8_t* held = &m_held[size_t(y) * size_t(m_width) + size_t(r.x)];
        m_heldCount -= std::count(held, held + r.width, uint8_t(1));
        std::fill(held, held + r.width, uint8_t(0));
    }
}

QImage FullResolutionCache::heldMask() const {
    QImage mask(m_width, m_height, QImage::Format_Grayscale8);
    for (int y = 0; y < m_height; ++y) {
        uchar* out = mask.scanLine(y);
        const uint8_t* held = &m_held[size_t(y) * size_t(m_width)];
        for (int x = 0; x < m_width; ++x)
            out[x] = held[x] ? 255 : 0;
    }
    return mask;
}

void FullResolutionCache::drawOver(QImage& frame, const PixelRect* clip) const {
    if (frame.width() != m_width || frame.height() != m_height || m_heldCount == 0)
        return;
    const PixelRect r = clip ? clipToView(*clip, m_width, m_height) : PixelRect{0, 0, m_width, m_height};
    for (int y = r.y; y < r.y + r.height; ++y) {
        uint8_t* out = frame.scanLine(y);
        const size_t rowStart = size_t(y) * size_t(m_width);
        for (int x = r.x; x < r.x + r.width; ++x)
            if (m_held[rowStart + size_t(x)])
                std::memcpy(out + size_t(x) * 4, &m_rgba[(rowStart + size_t(x)) * 4], 4);
    }
}

} // namespace fovea
