// DICOM load benchmark (issue 3): a phantom written as an uncompressed CT
// series, then loaded by Fovea and read raw, each in a child process so that
// peak RSS belongs to that step alone.
//   bench_dicomload [--size tiny|cenovix|vhf] [--dir DIR] [--keep] [--cold] [--cold-memory] [--runs N]
// prints one JSON object: load and raw-read throughput (medians of N
// interleaved runs), their ratio (target >= 0.5), peak RSS of the load and its
// ratio to the voxel bytes (target <= 1.25 x voxel bytes + 256 MiB).
//
// The raw baseline reads every file, in one read() each, into one freshly
// allocated buffer of the files' total size, allocated like a Volume (2 MiB
// aligned, transparent huge pages): a loader must also put the bytes into new
// memory, and first-touch page faults (the kernel zeroing fresh pages) are
// part of any read that ends in a new buffer. The former baseline, every file
// read into one small reused buffer that stays in the CPU cache and never
// faults, is reported too (raw_reused_ms) but not used for the ratio, and so
// is the fresh-buffer read done by one thread per core (raw_parallel_ms): the
// loader decodes on all cores, so first touch of its pages is parallel too.
//
// Memory: this VM hands freed memory back to its host (virtio-balloon free
// page reporting, after about 2 s), and touching such memory again costs a
// host fault: 2-3 s per GB, varying tenfold, which swamps whatever is being
// measured. So before each child a helper process touches and frees as much
// memory as the child will allocate (--cold-memory skips this): children then get
// memory the host still backs, and first touch costs what it costs on a
// workstation, the kernel zeroing fresh pages. Both contenders get the same.
#include "DicomLoader.h"
#include "DicomWriter.h"
#include "Phantom.h"

#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <thread>
#include <vector>

using namespace fovea;

namespace {

double peakRssBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) * 1024.0;
}

// User + system CPU time of this process so far, in ms.
double cpuMs() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    auto ms = [](timeval t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) / 1e3; };
    return ms(usage.ru_utime) + ms(usage.ru_stime);
}

void print(const QJsonObject& o) {
    std::fputs(QJsonDocument(o).toJson(QJsonDocument::Compact).constData(), stdout);
    std::fputs("\n", stdout);
}

std::vector<std::filesystem::path> filesOf(const QString& dir) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir.toStdString()))
        files.push_back(entry.path());
    return files;
}

// Reads `bytes` of `path` at `out`; returns the bytes read.
int64_t readWhole(const std::filesystem::path& path, char* out, int64_t bytes) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return 0;
    int64_t done = 0;
    while (done < bytes) {
        const ssize_t got = ::read(fd, out + done, size_t(bytes - done));
        if (got <= 0)
            break;
        done += got;
    }
    ::close(fd);
    return done;
}

enum class RawMode { Fresh, Reused, FreshParallel };

// Child: every file of the folder read into one fresh buffer of their total
// size (the fair baseline), or each into the same small buffer (reused), or
// into the fresh buffer by one thread per core, each its own run of files
// (parallel: what a raw read could do at best; reported, not the baseline).
int rawRead(const QString& dir, RawMode mode) {
    QElapsedTimer timer;
    timer.start();
    const double cpu0 = cpuMs();
    const std::vector<std::filesystem::path> files = filesOf(dir);
    std::vector<int64_t> sizes, offsets;
    int64_t total = 0;
    for (const auto& f : files) {
        offsets.push_back(total);
        total += sizes.emplace_back(int64_t(std::filesystem::file_size(f)));
    }
    // A Volume is the allocation any loader makes: same alignment, same huge pages.
    Volume fresh(mode == RawMode::Reused ? Dims{1, 1, 1} : Dims{(total + 1) / 2, 1, 1});
    char* out = reinterpret_cast<char*>(fresh.data());
    const size_t threads = mode == RawMode::FreshParallel ? size_t(std::max(1u, std::thread::hardware_concurrency())) : 1;
    std::vector<double> bytes(threads, 0.0);
    auto readRun = [&](size_t t) {
        std::vector<char> small;
        for (size_t i = files.size() * t / threads; i < files.size() * (t + 1) / threads; ++i) {
            if (mode == RawMode::Reused)
                small.resize(size_t(sizes[i]));
            char* to = mode == RawMode::Reused ? small.data() : out + offsets[i];
            bytes[t] += double(readWhole(files[i], to, sizes[i]));
        }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back(readRun, t);
    readRun(0);
    for (std::thread& t : pool)
        t.join();
    print({{"ms", double(timer.nsecsElapsed()) / 1e6}, {"cpu_ms", cpuMs() - cpu0},
           {"bytes", std::accumulate(bytes.begin(), bytes.end(), 0.0)}, {"peak_rss", peakRssBytes()}});
    return 0;
}

// Child: Fovea's loader, scan included.
int load(const QString& dir) {
    QElapsedTimer timer;
    timer.start();
    const double cpu0 = cpuMs();
    const DicomScan scan = scanDicom(dir.toStdString());
    const double scanMs = double(timer.nsecsElapsed()) / 1e6;
    const DicomVolume v = loadDicomSeries(*chooseSeries(scan, {}));
    print({{"ms", double(timer.nsecsElapsed()) / 1e6},
           {"cpu_ms", cpuMs() - cpu0},
           {"scan_ms", scanMs},
           {"voxel_bytes", double(v.volume.byteCount())},
           {"slices", double(v.volume.dims().z)},
           {"peak_rss", peakRssBytes()}});
    return 0;
}

// Drops the series' pages from the page cache (no root needed), so that a
// run reads from the disk as a first load after copying a CD would.
void evict(const QString& dir) {
    for (const auto& entry : std::filesystem::directory_iterator(dir.toStdString())) {
        const int fd = ::open(entry.path().c_str(), O_RDONLY);
        if (fd >= 0) {
            ::fdatasync(fd);
            ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
            ::close(fd);
        }
    }
}

// Child: touches and frees `bytes` of huge-page memory, so that the next
// process gets host-backed pages (see the top of this file). A process of
// its own: a forked child inherits its parent's peak RSS.
int warmFreeMemory(int64_t bytes) {
    void* p = ::mmap(nullptr, size_t(bytes), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        return 1;
    ::madvise(p, size_t(bytes), MADV_HUGEPAGE);
    for (int64_t i = 0; i < bytes; i += 4096)
        static_cast<volatile char*>(p)[i] = 1;
    ::munmap(p, size_t(bytes));
    return 0;
}

QJsonObject run(const QStringList& args) {
    QProcess p;
    p.start(QCoreApplication::applicationFilePath(), args);
    p.waitForFinished(-1);
    return QJsonDocument::fromJson(p.readAllStandardOutput()).object();
}

QJsonObject child(const QString& mode, const QString& dir, bool cold, int64_t warmBytes) {
    if (cold)
        evict(dir);
    if (warmBytes > 0)
        run({"warm-memory", QString::number(warmBytes)});
    return run({mode, dir});
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// Medians over the runs of one child mode.
struct Runs {
    std::vector<double> ms, cpuMs;
    QJsonObject last;
    void add(const QJsonObject& o) {
        ms.push_back(o["ms"].toDouble());
        cpuMs.push_back(o["cpu_ms"].toDouble());
        last = o;
    }
};

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    const QStringList args = app.arguments().mid(1);
    if (args.size() == 2 && args[0] == "raw")
        return rawRead(args[1], RawMode::Fresh);
    if (args.size() == 2 && args[0] == "raw-reused")
        return rawRead(args[1], RawMode::Reused);
    if (args.size() == 2 && args[0] == "raw-parallel")
        return rawRead(args[1], RawMode::FreshParallel);
    if (args.size() == 2 && args[0] == "load")
        return load(args[1]);
    if (args.size() == 2 && args[0] == "warm-memory")
        return warmFreeMemory(args[1].toLongLong());
    auto option = [&](const char* name, const QString& fallback) {
        return args.contains(name) ? args.value(int(args.indexOf(name)) + 1) : fallback;
    };
    const QString sizeName = option("--size", "vhf");
    const auto size = phantomSizeFromName(sizeName.toStdString());
    const int runs = std::max(1, option("--runs", "5").toInt());
    if (!size) {
        std::fprintf(stderr, "unknown size %s\n", qPrintable(sizeName));
        return 1;
    }
    QTemporaryDir temp;
    temp.setAutoRemove(!args.contains("--keep"));
    const QString dir = option("--dir", temp.filePath("series"));
    QElapsedTimer timer;
    if (!QDir(dir).exists()) {
        timer.start();
        writeDicomSeries(makePhantom(*size), dir.toStdString());
        std::fprintf(stderr, "wrote %s in %.1f s\n", qPrintable(dir), double(timer.elapsed()) / 1e3);
    }
    // Warm: all contenders read from the page cache (a first raw read warms
    // it). Cold (--cold): each run reads from the disk.
    const bool cold = args.contains("--cold");
    if (!cold)
        child("raw-reused", dir, false, 0);
    int64_t folderBytes = 0;
    for (const auto& f : filesOf(dir))
        folderBytes += int64_t(std::filesystem::file_size(f));
    const int64_t warmBytes = args.contains("--cold-memory") ? 0 : folderBytes + folderBytes / 4;
    Runs raw, reused, parallel, loaded;
    for (int r = 0; r < runs; ++r) { // interleaved: this machine drifts by +-30 %
        raw.add(child("raw", dir, cold, warmBytes));
        reused.add(child("raw-reused", dir, cold, warmBytes));
        parallel.add(child("raw-parallel", dir, cold, warmBytes));
        loaded.add(child("load", dir, cold, warmBytes));
    }
    const double bytes = raw.last["bytes"].toDouble(), voxelBytes = loaded.last["voxel_bytes"].toDouble();
    const double rawMBs = bytes / 1e6 / (median(raw.ms) / 1e3);
    const double loadMBs = bytes / 1e6 / (median(loaded.ms) / 1e3);
    const double rssLimit = 1.25 * voxelBytes + 256.0 * 1024 * 1024;
    const double peakRss = loaded.last["peak_rss"].toDouble();
    print({{"size", sizeName},
           {"cache", cold ? "cold" : "warm"},
           {"memory", warmBytes > 0 ? "host-backed" : "as found"},
           {"runs", runs},
           {"slices", loaded.last["slices"]},
           {"file_bytes", bytes},
           {"raw_ms", median(raw.ms)},
           {"raw_cpu_ms", median(raw.cpuMs)},
           {"raw_reused_ms", median(reused.ms)},
           {"raw_parallel_ms", median(parallel.ms)},
           {"load_ms", median(loaded.ms)},
           {"load_cpu_ms", median(loaded.cpuMs)},
           {"load_ms_min", *std::min_element(loaded.ms.begin(), loaded.ms.end())},
           {"raw_ms_min", *std::min_element(raw.ms.begin(), raw.ms.end())},
           {"scan_ms", loaded.last["scan_ms"]},
           {"raw_mb_s", rawMBs},
           {"load_mb_s", loadMBs},
           {"throughput_ratio", loadMBs / rawMBs},
           {"throughput_ratio_vs_reused", median(reused.ms) / median(loaded.ms)},
           {"throughput_ratio_vs_parallel", median(parallel.ms) / median(loaded.ms)},
           {"throughput_ok", loadMBs / rawMBs >= 0.5},
           {"peak_rss", peakRss},
           {"peak_rss_ratio", peakRss / voxelBytes},
           {"peak_rss_ok", peakRss <= rssLimit}});
    return 0;
}
