// DICOM load benchmark (issue 3): a phantom written as an uncompressed CT
// series, then loaded by Fovea and read raw, each in a child process so that
// peak RSS belongs to that step alone.
//   bench_dicomload [--size tiny|cenovix|vhf] [--dir DIR] [--keep] [--cold]
// prints one JSON object: load and raw-read throughput, their ratio (target
// >= 0.5), peak RSS of the load and its ratio to the voxel bytes (target
// <= 1.25 x voxel bytes + 256 MiB).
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
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace fovea;

namespace {

double peakRssBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) * 1024.0;
}

void print(const QJsonObject& o) {
    std::fputs(QJsonDocument(o).toJson(QJsonDocument::Compact).constData(), stdout);
    std::fputs("\n", stdout);
}

// Child: every file of the folder read whole into one reused buffer.
int rawRead(const QString& dir) {
    QElapsedTimer timer;
    timer.start();
    std::vector<char> buffer;
    double bytes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir.toStdString())) {
        std::ifstream in(entry.path(), std::ios::binary);
        buffer.resize(size_t(entry.file_size()));
        in.read(buffer.data(), std::streamsize(buffer.size()));
        bytes += double(in.gcount());
    }
    print({{"ms", double(timer.nsecsElapsed()) / 1e6}, {"bytes", bytes}, {"peak_rss", peakRssBytes()}});
    return 0;
}

// Child: Fovea's loader, scan included.
int load(const QString& dir) {
    QElapsedTimer timer;
    timer.start();
    const DicomScan scan = scanDicom(dir.toStdString());
    const double scanMs = double(timer.nsecsElapsed()) / 1e6;
    const DicomVolume v = loadDicomSeries(*chooseSeries(scan, {}));
    print({{"ms", double(timer.nsecsElapsed()) / 1e6},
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

QJsonObject child(const QString& mode, const QString& dir) {
    QProcess p;
    p.start(QCoreApplication::applicationFilePath(), {mode, dir});
    p.waitForFinished(-1);
    return QJsonDocument::fromJson(p.readAllStandardOutput()).object();
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    const QStringList args = app.arguments().mid(1);
    if (args.size() == 2 && args[0] == "raw")
        return rawRead(args[1]);
    if (args.size() == 2 && args[0] == "load")
        return load(args[1]);
    const QString sizeName = args.contains("--size") ? args.value(int(args.indexOf("--size")) + 1) : "vhf";
    const auto size = phantomSizeFromName(sizeName.toStdString());
    if (!size) {
        std::fprintf(stderr, "unknown size %s\n", qPrintable(sizeName));
        return 1;
    }
    QTemporaryDir temp;
    temp.setAutoRemove(!args.contains("--keep"));
    const QString dir = args.contains("--dir") ? args.value(int(args.indexOf("--dir")) + 1) : temp.filePath("series");
    QElapsedTimer timer;
    if (!QDir(dir).exists()) {
        timer.start();
        writeDicomSeries(makePhantom(*size), dir.toStdString());
        std::fprintf(stderr, "wrote %s in %.1f s\n", qPrintable(dir), double(timer.elapsed()) / 1e3);
    }
    // Warm: both contenders read from the page cache. Cold (--cold): from disk.
    const bool cold = args.contains("--cold");
    if (cold)
        evict(dir);
    else
        child("raw", dir);
    const QJsonObject raw = child("raw", dir);
    if (cold)
        evict(dir);
    const QJsonObject loaded = child("load", dir);
    const double bytes = raw["bytes"].toDouble(), voxelBytes = loaded["voxel_bytes"].toDouble();
    const double rawMBs = bytes / 1e6 / (raw["ms"].toDouble() / 1e3);
    const double loadMBs = bytes / 1e6 / (loaded["ms"].toDouble() / 1e3);
    const double rssLimit = 1.25 * voxelBytes + 256.0 * 1024 * 1024;
    print({{"size", sizeName},
           {"cache", cold ? "cold" : "warm"},
           {"slices", loaded["slices"]},
           {"file_bytes", bytes},
           {"raw_ms", raw["ms"]},
           {"load_ms", loaded["ms"]},
           {"scan_ms", loaded["scan_ms"]},
           {"raw_mb_s", rawMBs},
           {"load_mb_s", loadMBs},
           {"throughput_ratio", loadMBs / rawMBs},
           {"throughput_ok", loadMBs / rawMBs >= 0.5},
           {"peak_rss", loaded["peak_rss"]},
           {"peak_rss_ratio", loaded["peak_rss"].toDouble() / voxelBytes},
           {"peak_rss_ok", loaded["peak_rss"].toDouble() <= rssLimit}});
    return 0;
}
