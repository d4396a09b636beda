// Issue 18's out-of-core measurements: a phantom streamed into the brick
// cache (time, peak RSS against its voxel bytes), then ROIs of paper-vhf's
// view rendered from the footprint read out of the cache, cold (the file's
// pages dropped from the page cache) and warm, beside the same ROIs from the
// volume in memory.
//   bench_outofcore [--size vhf|cenovix|giant] [--dir DIR] [--runs N] [--out FILE.csv] [--keep]
#include "BrickFile.h"
#include "CpuRayCaster.h"
#include "Median.h"
#include "MinMaxBlocks.h"
#include "Phantom.h"
#include "PreparedTransferFunction.h"
#include "RayFootprint.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QTemporaryDir>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <optional>
#include <unistd.h>
#include <vector>

using namespace fovea;

namespace {

double peakRssMiB() {
    QFile status(QStringLiteral("/proc/self/status"));
    if (!status.open(QIODevice::ReadOnly))
        return 0;
    for (const QByteArray& line : status.readAll().split('\n'))
        if (line.startsWith("VmHWM:"))
            return line.mid(6).trimmed().split(' ').front().toDouble() / 1024.0;
    return 0;
}

// Drops the file's pages from the page cache: the next read comes from disk.
void dropFromPageCache(const QString& path) {
    const int fd = ::open(QFile::encodeName(path).constData(), O_RDONLY);
    if (fd < 0)
        return;
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
}

double ms(const QElapsedTimer& t) {
    return double(t.nsecsElapsed()) / 1e6;
}

// A centred view rectangle of `area` of the view, with the view's aspect.
PixelRect centredRoi(int w, int h, double area) {
    const int rw = int(std::lround(w * std::sqrt(area))),
              rh = int(std::lround(h * std::sqrt(area)));
    return {(w - rw) / 2, (h - rh) / 2, rw, rh};
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCommandLineParser parser;
    parser.addHelpOption();
    parser.addOptions({{"size", "Phantom: tiny, cenovix, vhf or giant.", "NAME", "vhf"},
                       {"dir", "Folder for the brick cache (default: a temporary one).", "DIR"},
                       {"runs", "Frames per configuration (median).", "N", "5"},
                       {"out", "CSV to write.", "FILE", ""},
                       {"keep", "Keep the brick file."},
                       {"no-memory", "Skip the in-memory comparison (a volume larger than RAM)."}});
    parser.process(app);
    const std::optional<PhantomSize> size = phantomSizeFromName(parser.value("size").toStdString());
    if (!size) {
        std::fprintf(stderr, "bench_outofcore: unknown --size\n");
        return 1;
    }
    QTemporaryDir temp;
    const QString dir = parser.isSet("dir") ? parser.value("dir") : temp.path();
    QDir().mkpath(dir);
    const QString path = QDir(dir).filePath(QString::fromStdString(phantomName(*size)) + ".fvb");
    const int runs = std::max(1, parser.value("runs").toInt());
    const VolumeGeometry g = phantomGeometry(*size);
    const double voxelMiB = double(g.dims.x * g.dims.y * g.dims.z * 2) / double(1 << 20);

    QElapsedTimer t;
    t.start();
    if (!writePhantomBrickFile(*size, path, brickCacheKey("phantom", g)))
        return 1;
    const double convertMs = ms(t), convertRss = peakRssMiB();
    std::printf("convert %s: %.0f ms, %.0f MiB of voxels, peak RSS %.0f MiB\n",
                qPrintable(parser.value("size")), convertMs, voxelMiB, convertRss);

    const auto file = BrickFile::open(path);
    t.restart();
    MinMaxBlocks blocks(g.dims);
    {
        const int64_t slab = BrickFileWriter::BrickSide;
        std::vector<int16_t> slices(size_t(g.dims.x * g.dims.y * slab));
        for (int64_t z = 0; z < g.dims.z; z += slab) {
            const int64_t count = std::min(slab, g.dims.z - z);
            file->read({{0, 0, z}, {g.dims.x - 1, g.dims.y - 1, z + count - 1}}, slices.data());
            blocks.addSlices(z, count, slices.data());
        }
        blocks.finish();
    }
    std::printf("min/max blocks from the bricks: %.0f ms\n", ms(t));

    Camera camera;
    camera.position = {0, 0, 1534.0 * double(g.dims.z) / 1734.0 * g.spacing.z};
    const int w = 720, h = 380;
    RayCastSettings settings;
    settings.sampleDistance = 1.73 * g.spacing.z;
    const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), g.valueMap,
                                      blocks);
    std::vector<uint8_t> rgba(size_t(w * h * 4));

    struct Row {
        double area, windowMiB, coldRead, coldRender, warmRead, warmRender, memoryRender;
    };
    std::vector<Row> rows;
    for (double area : {0.1, 0.25}) {
        const PixelRect roi = centredRoi(w, h, area);
        const IndexBox box = rayFootprint(camera, w, h, roi, g);
        Row r{area, double(box.voxelCount() * 2) / double(1 << 20), 0, 0, 0, 0, 0};
        std::vector<double> coldRead, coldRender, warmRead, warmRender;
        for (int i = 0; i < runs; ++i)
            for (bool cold : {true, false}) {
                if (cold)
                    dropFromPageCache(path);
                t.restart();
                std::vector<int16_t> window(size_t(box.voxelCount()));
                file->read(box, window.data());
                (cold ? coldRead : warmRead).push_back(ms(t));
                t.restart();
                CpuRayCaster(g, {window.data(), box}, blocks)
                    .render(camera, w, h, roi, tf, settings, rgba.data(), w * 4);
                (cold ? coldRender : warmRender).push_back(ms(t));
            }
        r.coldRead = median(coldRead), r.coldRender = median(coldRender);
        r.warmRead = median(warmRead), r.warmRender = median(warmRender);
        rows.push_back(r);
    }
    const double outOfCoreRss = peakRssMiB();
    if (!parser.isSet("no-memory")) {
        const Volume volume = makePhantom(*size);
        const MinMaxBlocks memoryBlocks(volume);
        for (Row& r : rows) {
            const PixelRect roi = centredRoi(w, h, r.area);
            std::vector<double> times;
            for (int i = 0; i < runs; ++i) {
                t.restart();
                CpuRayCaster(volume, memoryBlocks)
                    .render(camera, w, h, roi, tf, settings, rgba.data(), w * 4);
                times.push_back(ms(t));
            }
            r.memoryRender = median(times);
        }
    }
    FILE* csv =
        parser.value("out").isEmpty() ? nullptr : std::fopen(qPrintable(parser.value("out")), "w");
    if (csv)
        std::fprintf(
            csv,
            "size,voxel_mib,convert_ms,convert_peak_rss_mib,roi_fraction,window_mib,cold_read_ms,"
            "cold_render_ms,warm_read_ms,warm_render_ms,memory_render_ms,out_of_core_peak_rss_"
            "mib\n");
    for (const Row& r : rows) {
        std::printf("ROI %.0f %%: window %.0f MiB | cold: read %.0f ms + render %.1f ms | warm: "
                    "read %.0f ms + "
                    "render %.1f ms | in memory: render %.1f ms\n",
                    100 * r.area, r.windowMiB, r.coldRead, r.coldRender, r.warmRead, r.warmRender,
                    r.memoryRender);
        if (csv)
            std::fprintf(csv, "%s,%.1f,%.0f,%.0f,%.2f,%.1f,%.1f,%.2f,%.1f,%.2f,%.2f,%.0f\n",
                         qPrintable(parser.value("size")), voxelMiB, convertMs, convertRss, r.area,
                         r.windowMiB, r.coldRead, r.coldRender, r.warmRead, r.warmRender,
                         r.memoryRender, outOfCoreRss);
    }
    std::printf("peak RSS through the out-of-core ROIs: %.0f MiB (voxels %.0f MiB)\n", outOfCoreRss,
                voxelMiB);
    if (csv)
        std::fclose(csv);
    if (parser.isSet("keep"))
        std::printf("kept %s\n", qPrintable(path));
    else
        QFile::remove(path);
    return 0;
}
