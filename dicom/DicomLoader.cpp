#include "DicomLoader.h"

#include "DicomCodecs.h"
#include "DicomPixels.h"
#include "ParallelRows.h"
#include "VolumeChecks.h"


#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <filesystem>
#include <tuple>

namespace fovea {
namespace {

constexpr double CtAir = -1000.0;
// Tables shared by all threads, one per distinct (layout, rescale). Beyond
// this many (a multi-frame file whose frames each carry their own rescale)
// each thread builds the table of the slice in hand instead, so the tables
// cost threads x one table however many rescales a file declares.
constexpr size_t MaxSharedLuts = 8;

// Layout, rescale and padding: everything a PixelLut depends on.
using LutKey = std::tuple<int, int, int, bool, double, double, std::optional<int32_t>, std::optional<int32_t>>;

// A PixelLut holds per word an int16, an exact flag and the double value.
constexpr int64_t LutBytesPerWord = int64_t(sizeof(int16_t) + sizeof(uint8_t) + sizeof(double));

struct PassResult {
    bool exact = true;
    double lo = 1e300, hi = -1e300;
};

// Everything one decoding pass needs, shared read-only by the threads.
class SeriesDecoder {
  public:
    SeriesDecoder(const DicomSeries& series, double paddingTarget) : m_series(series), m_paddingTarget(paddingTarget) {
        for (size_t k = 0; k < series.geometry.slices.size(); ++k)
            if (series.geometry.slices[k].frame >= 0)
                m_readSlices.push_back(int64_t(k));
    }

    int64_t sliceCount() const { return int64_t(m_readSlices.size()); }
    int threads() const { return std::min(idealRenderThreads(), int(std::max<int64_t>(sliceCount(), 1))); }
    size_t distinctLutCount() const {
        std::set<LutKey> keys;
        for (int64_t k : m_readSlices)
            keys.insert(lutKey(k));
        return keys.size();
    }
    // What run() allocates besides the volume, for the loader's memory plan.
    void planMemory(MemoryPlan& plan) const {
        int64_t frameBytes = 0, words = 0;
        for (const DicomFileHeader& f : m_series.files) {
            frameBytes = std::max(frameBytes, f.layout.bytesPerFrame());
            words = std::max(words, int64_t(1) << f.layout.bitsAllocated);
        }
        const size_t tables = distinctLutCount();
        const int64_t lut = words * LutBytesPerWord;
        plan.add(int64_t(std::min(tables, MaxSharedLuts)), lut, "shared value tables");
        const int64_t ownTable = tables > MaxSharedLuts ? lut : 0;
        // A frame buffer, the words-seen flags of convert() and, unshared, a table.
        plan.add(threads(), frameBytes + words + ownTable, "per-thread frame buffers and tables");
    }

    // Decodes every read slice; writes into `volume` unless it is null.
    PassResult run(ValueMap map, Volume* volume, const LoadProgress& progress, const std::atomic<bool>* cancel) {
        buildLuts(map);
        const int threads = this->threads();
        const auto perThread = static_cast<size_t>(threads);
        std::vector<FrameDecoder> decoders(perThread);
        std::vector<PassResult> results(perThread);
        std::vector<std::vector<uint8_t>> scratch(perThread);
        std::vector<ThreadLut> threadLuts(perThread);
        std::atomic<bool> stop{false};
        std::atomic<int64_t> done{0};
        runInterleavedRows(int(sliceCount()), threads, [&](int row) {
            // Rows are interleaved, so row % threads names this row's thread.
            const size_t t = size_t(row % threads);
            if (cancel && cancel->load()) {
                stop = true;
                return;
            }
            try {
                const int64_t k = m_readSlices[size_t(row)];
                decodeSlice(k, decoders[t], scratch[t], lutFor(k, threadLuts[t]), volume, results[t]);
            } catch (const std::exception& e) {
                std::lock_guard lock(m_errorMutex);
                if (m_error.empty())
                    m_error = e.what();
                stop = true;
            }
            if (progress)
                progress(++done, sliceCount());
        }, &stop);
        if (!m_error.empty())
            throw InputError(m_error);
        if (cancel && cancel->load())
            throw InputError("loading was cancelled");
        PassResult total;
        for (const PassResult& r : results) {
            total.exact = total.exact && r.exact;
            total.lo = std::min(total.lo, r.lo);
            total.hi = std::max(total.hi, r.hi);
        }
        return total;
    }

  private:
    const DicomFileHeader& fileOf(int64_t slice) const {
        const int frame = m_series.geometry.slices[size_t(slice)].frame;
        return m_series.files[size_t(m_series.frames[size_t(frame)].file)];
    }
    const DicomFrame& frameOf(int64_t slice) const {
        const FrameRef ref = m_series.frames[size_t(m_series.geometry.slices[size_t(slice)].frame)];
        return m_series.files[size_t(ref.file)].frames[size_t(ref.frame)];
    }
    LutKey lutKey(int64_t k) const {
        const DicomFileHeader& file = fileOf(k);
        const PixelLayout& l = file.layout;
        return {l.bitsAllocated, l.bitsStored, l.highBit, l.isSigned, frameOf(k).slope, frameOf(k).intercept,
                file.paddingValue, file.paddingLimit};
    }
    ValueConversion conversionOf(int64_t k) const {
        const DicomFileHeader& file = fileOf(k);
        return {frameOf(k), file.paddingValue, file.paddingLimit, m_paddingTarget, m_map};
    }

    // The table a thread built last, when tables are not shared.
    struct ThreadLut {
        std::optional<LutKey> key;
        std::optional<PixelLut> lut;
    };

    // One table per distinct (layout, rescale), usually a single one, shared
    // by all threads; none when there are more than MaxSharedLuts.
    void buildLuts(ValueMap map) {
        m_map = map;
        m_luts.clear();
        m_lutOfSlice.assign(m_series.geometry.slices.size(), -1);
        if (distinctLutCount() > MaxSharedLuts)
            return;
        std::map<LutKey, int> index;
        for (int64_t k : m_readSlices) {
            auto [it, inserted] = index.try_emplace(lutKey(k), int(m_luts.size()));
            if (inserted)
                m_luts.emplace_back(fileOf(k).layout, conversionOf(k));
            m_lutOfSlice[size_t(k)] = it->second;
        }
    }

    const PixelLut& lutFor(int64_t k, ThreadLut& own) const {
        if (m_lutOfSlice[size_t(k)] >= 0)
            return m_luts[size_t(m_lutOfSlice[size_t(k)])];
        const LutKey key = lutKey(k);
        if (own.key != key) {
            if (own.lut)
                own.lut->assign(fileOf(k).layout, conversionOf(k)); // in place: one table's memory per thread
            else
                own.lut.emplace(fileOf(k).layout, conversionOf(k));
            own.key = key;
        }
        return *own.lut;
    }

    void decodeSlice(int64_t k, FrameDecoder& decoder, std::vector<uint8_t>& scratch, const PixelLut& lut,
                     Volume* volume, PassResult& result) const {
        const FrameRef ref = m_series.frames[size_t(m_series.geometry.slices[size_t(k)].frame)];
        const DicomFileHeader& file = m_series.files[size_t(ref.file)];
        const PixelLayout& l = file.layout;
        const int64_t pixels = l.pixelsPerFrame();
        if (l.rows != m_series.geometry.dims.y || l.columns != m_series.geometry.dims.x)
            throw InputError(file.path + ": slice size differs from the series");
        int16_t* slice = volume ? volume->data() + k * pixels : nullptr;
        // 16-bit words decode in place in the volume; 8-bit ones need room of their own.
        void* words = slice;
        if (!slice || l.bitsAllocated == 8) {
            scratch.resize(size_t(l.bytesPerFrame()));
            words = scratch.data();
        }
        decoder.decode(file, ref.frame, words);
        if (l.bitsAllocated == 16)
            convert(static_cast<const uint16_t*>(words), pixels, lut, slice, result);
        else
            convert(static_cast<const uint8_t*>(words), pixels, lut, slice, result);
    }

    template <typename Word>
    static void convert(const Word* words, int64_t count, const PixelLut& lut, int16_t* out, PassResult& result) {
        if (lut.allExact() && out) {
            // The common CT case: nothing to learn about the values, and for
            // signed 16-bit HU nothing to convert either.
            if (!lut.isIdentity() || static_cast<const void*>(words) != out)
                for (int64_t i = 0; i < count; ++i)
                    out[i] = lut[words[i]];
            return;
        }
        bool exact = true;
        // Which words occur, so exactness and range cost one table pass, not one per pixel.
        std::vector<uint8_t> seen(lut.size(), 0);
        for (int64_t i = 0; i < count; ++i) {
            const Word w = words[i];
            seen[w] = 1;
            if (out)
                out[i] = lut[w];
        }
        for (size_t w = 0; w < seen.size(); ++w) {
            if (!seen[w])
                continue;
            exact = exact && lut.exact(uint32_t(w));
            result.lo = std::min(result.lo, lut.value(uint32_t(w)));
            result.hi = std::max(result.hi, lut.value(uint32_t(w)));
        }
        result.exact = result.exact && exact;
    }

    const DicomSeries& m_series;
    double m_paddingTarget;
    ValueMap m_map;
    std::vector<int64_t> m_readSlices;
    std::vector<PixelLut> m_luts;
    std::vector<int> m_lutOfSlice;
    std::mutex m_errorMutex;
    std::string m_error;
};

// The range of data values the headers allow, and whether all are integers.
struct HeaderRange {
    double lo = 1e300, hi = -1e300;
    bool integral = true;
    bool commonRescale = true;
};

HeaderRange headerRange(const DicomSeries& series, double paddingTarget) {
    HeaderRange r;
    const DicomFrame& first = series.files.front().frames.front();
    for (const DicomFileHeader& file : series.files) {
        const auto [smin, smax] = storedRange(file.layout);
        for (const DicomFrame& f : file.frames) {
            const double a = f.slope * smin + f.intercept, b = f.slope * smax + f.intercept;
            r.lo = std::min({r.lo, a, b});
            r.hi = std::max({r.hi, a, b});
            r.integral = r.integral && f.slope == std::round(f.slope) && f.intercept == std::round(f.intercept);
            r.commonRescale = r.commonRescale && f.slope == first.slope && f.intercept == first.intercept;
        }
        if (file.paddingValue) {
            r.lo = std::min(r.lo, paddingTarget);
            r.hi = std::max(r.hi, paddingTarget);
        }
    }
    return r;
}

bool fitsInt16(double lo, double hi) { return lo >= -32768 && hi <= 32767; }

// Stores the raw stored values themselves (shifted into int16): exact for
// any rescale when every frame shares one.
ValueMap rawValueMap(const DicomSeries& series) {
    const DicomFrame& f = series.files.front().frames.front();
    int32_t smin = 0, smax = 0;
    for (const DicomFileHeader& file : series.files) {
        smin = std::min(smin, storedRange(file.layout).first);
        smax = std::max(smax, storedRange(file.layout).second);
    }
    const double shift = smax > 32767 ? double(smin) + 32768.0 : 0.0;
    return {f.slope, f.intercept + f.slope * shift};
}

// The map that keeps [lo, hi], as VolumeFileReader builds it.
ValueMap rangeValueMap(double lo, double hi, bool integral, std::vector<std::string>& warnings) {
    if (integral && fitsInt16(lo, hi))
        return {1.0, 0.0};
    if (integral && hi - lo <= 65535)
        return {1.0, lo + 32768.0};
    ValueMap map{(hi - lo) / 65535.0, lo + 32768.0 * (hi - lo) / 65535.0};
    if (map.scale == 0)
        map.scale = 1.0;
    warnings.push_back("values were quantised to 16 bits (step " + std::to_string(map.scale) + ")");
    return map;
}

void fillMissingSlices(const StackGeometry& g, Volume& volume) {
    const int64_t pixels = g.dims.x * g.dims.y;
    for (size_t k = 0; k < g.slices.size(); ++k) {
        const StackSlice& s = g.slices[k];
        if (s.frame >= 0)
            continue;
        const int16_t* below = volume.data() + int64_t(s.below) * pixels;
        const int16_t* above = volume.data() + int64_t(s.above) * pixels;
        int16_t* out = volume.data() + int64_t(k) * pixels;
        for (int64_t i = 0; i < pixels; ++i)
            out[i] = int16_t(std::lround((1.0 - s.weight) * below[i] + s.weight * above[i]));
    }
}

// Decodes into `volume` under the best map; a second pass only when values
// turn out not to fit the first choice.
ValueMap decodeWithBestMap(const DicomSeries& series, SeriesDecoder& decoder, Volume& volume,
                           const LoadProgress& progress, const std::atomic<bool>* cancel,
                           std::vector<std::string>& warnings, double paddingTarget) {
    const HeaderRange range = headerRange(series, paddingTarget);
    if (!range.integral && !range.commonRescale) {
        // Per-slice fractional rescale: measure first, then quantise over what is there.
        const PassResult measured = decoder.run({1.0, 0.0}, nullptr, progress, cancel);
        const ValueMap map = rangeValueMap(measured.lo, measured.hi, false, warnings);
        decoder.run(map, &volume, progress, cancel);
        return map;
    }
    // CT in HU gets the identity; other data its raw stored values under the shared rescale.
    const ValueMap first = range.integral ? ValueMap{1.0, 0.0} : rawValueMap(series);
    const PassResult pass = decoder.run(first, &volume, progress, cancel);
    if (pass.exact)
        return first;
    // Integral values spanning more than 16 bits (an integral slope > 1) may
    // still be exact as the raw stored words under their shared rescale.
    if (range.integral && range.commonRescale && pass.hi - pass.lo > 65535) {
        const ValueMap raw = rawValueMap(series);
        if (decoder.run(raw, &volume, progress, cancel).exact)
            return raw;
    }
    const ValueMap second = rangeValueMap(pass.lo, pass.hi, range.integral, warnings);
    decoder.run(second, &volume, progress, cancel);
    return second;
}

// Every buffer the load makes, checked before the first byte is touched:
// the voxels, the value tables, and per thread a frame buffer, a table and
// (for compressed files, which DCMTK holds whole) the largest such file.
void planLoadMemory(const DicomSeries& series, const SeriesDecoder& decoder) {
    const StackGeometry& g = series.geometry;
    MemoryPlan plan("series " + series.uid + " (" + std::to_string(g.dims.x) + "x" + std::to_string(g.dims.y) + "x" +
                    std::to_string(g.dims.z) + " voxels)");
    const int64_t voxels = VoxelGrid(g.dims).voxelCount();
    // Beyond the memory budget the voxels go to disk (VoxelStoragePolicy).
    if (!voxelsGoToDisk(voxels))
        plan.add(voxels, int64_t(sizeof(int16_t)), "voxels");
    decoder.planMemory(plan);
    int64_t largestCompressed = 0;
    for (const DicomFileHeader& f : series.files) {
        std::error_code ec;
        if (f.layout.encapsulated)
            largestCompressed = std::max(largestCompressed, int64_t(std::filesystem::file_size(f.path, ec)));
    }
    plan.add(decoder.threads(), largestCompressed, "compressed files held while decoding");
    plan.check();
}

// Rescaled values must stay finite numbers (a huge slope would make the
// value map, and every voxel under it, garbage).
void checkValueRange(const DicomSeries& series, double paddingTarget) {
    const HeaderRange r = headerRange(series, paddingTarget);
    constexpr double MaxValue = 1e30;
    if (!(std::abs(r.lo) <= MaxValue && std::abs(r.hi) <= MaxValue))
        throw InputError("series " + series.uid + ": RescaleSlope and RescaleIntercept map the stored values to " +
                         std::to_string(r.lo) + " .. " + std::to_string(r.hi) + ", beyond ±1e30");
}

} // namespace

DicomVolume loadDicomSeries(const DicomSeries& series, const LoadProgress& progress, const std::atomic<bool>* cancel) {
    registerDicomDecoders();
    quietDicomLogging();
    if (series.files.empty())
        throw InputError("series " + series.uid + " has no images");
    const StackGeometry& g = series.geometry;
    DicomVolume result;
    result.seriesUid = series.uid;
    result.modality = series.modality;
    result.description = series.description;
    result.study = series.files.front().study;
    result.sliceThickness = series.files.front().sliceThickness;
    for (const StackSlice& slice : g.slices) {
        const int frame = slice.frame >= 0 ? slice.frame
                          : slice.below >= 0 && size_t(slice.below) < g.slices.size() ? g.slices[size_t(slice.below)].frame
                                                                                      : -1;
        const bool known = frame >= 0 && size_t(frame) < series.frames.size() &&
                           size_t(series.frames[size_t(frame)].file) < series.files.size();
        result.slicePaths.push_back(known ? series.files[size_t(series.frames[size_t(frame)].file)].path : std::string());
    }
    result.warnings = series.warnings;
    const double paddingTarget =
        series.modality == "CT" ? CtAir : headerRange(series, 0.0).lo; // lowest representable value
    checkValueRange(series, paddingTarget);
    {
        // Geometry first: a bad grid is refused before anything is allocated.
        Vec3 spacing = g.spacing;
        Mat3 direction = g.direction;
        std::vector<std::string> ignored; // the full check below repeats any warning
        checkGridGeometry(g.dims, spacing, g.origin, direction, ignored);
    }
    SeriesDecoder decoder(series, paddingTarget);
    planLoadMemory(series, decoder);
    const bool cacheable = voxelsGoToDisk(VoxelGrid(g.dims).voxelCount());
    CachedVolume storage(cacheable ? seriesIdentity(series) : std::string(),
                         {g.dims, g.spacing, g.origin, g.direction, {}}, cancel, progress);
    result.cache = storage.use();
    if (storage.reused()) {
        // The decoder's warnings, as the load that built the cache gave them.
        result.warnings.insert(result.warnings.end(), storage.notes().begin(), storage.notes().end());
        result.volume = storage.finish({});
        return result;
    }
    const size_t scanWarnings = result.warnings.size();
    Volume& volume = storage.volume();
    volume.valueMap = decodeWithBestMap(series, decoder, volume, progress, cancel, result.warnings, paddingTarget);
    fillMissingSlices(g, volume);
    checkVolumeGeometry(volume, result.warnings);
    volume.releaseResidentPages(); // a volume on disk: the decoded pages stay in its file
    result.volume = storage.finish({result.warnings.begin() + std::ptrdiff_t(scanWarnings), result.warnings.end()});
    // Why an earlier cache of the series was not used.
    result.warnings.insert(result.warnings.end(), storage.notes().begin(), storage.notes().end());
    return result;
}

std::string seriesIdentity(const DicomSeries& series) {
    std::string identity = "dicom series " + series.uid + ":";
    for (const DicomFileHeader& f : series.files)
        identity += fileIdentity(f.path);
    return identity;
}

std::string nothingLoadableMessage(const std::string& path, const DicomScan& scan, const std::string& uid) {
    if (!uid.empty() && !scan.series.empty()) {
        std::string known;
        for (const DicomSeries& s : scan.series) {
            if (!known.empty())
                known += ", ";
            known += s.uid;
        }
        return path + ": no series with UID " + uid + " (found " + known + ")";
    }
    if (scan.skipped.empty())
        return path + ": no DICOM image series found";
    const SkippedFile& first = scan.skipped.front();
    if (scan.skipped.size() == 1 && first.path == path)
        return path + ": " + first.reason;
    return path + ": no loadable image series (" + std::to_string(scan.skipped.size()) + " file(s) skipped; first " +
           first.path + ": " + first.reason + ")";
}

DicomVolume openDicom(const std::string& path, const std::string& seriesUid, const LoadProgress& progress,
                      const std::atomic<bool>* cancel) {
    const DicomScan scan = scanDicom(path, cancel);
    if (cancel && cancel->load())
        throw InputError("loading was cancelled");
    const DicomSeries* series = chooseSeries(scan, seriesUid);
    if (!series)
        throw InputError(nothingLoadableMessage(path, scan, seriesUid));
    return loadDicomSeries(*series, progress, cancel);
}

} // namespace fovea
