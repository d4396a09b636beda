// Writes the seed corpora of the DICOM, DICOMDIR, brick file and scene fuzz targets
// into tests/fuzz/corpus (run by hand after a change to the writers or to
// the bad-input shapes; the output is committed, a few KiB a file):
//   fovea_fuzz_seeds SOURCE_DIR
// Seeds come from the project's own DICOM writer (every transfer syntax,
// multi-frame, MR with per-frame rescale) and the bad-input suite's shapes
// built byte by byte (tests/dicom/DicomBytes.h).
#include "BrickFile.h"
#include "DicomBytes.h"
#include "DicomWriter.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <cstdio>
#include <filesystem>

using namespace fovea;
using namespace fovea::test;

namespace {

void write(const QString& folder, const QString& name, const QByteArray& bytes) {
    QDir().mkpath(folder);
    QFile f(folder + "/" + name);
    if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size())
        std::fprintf(stderr, "cannot write %s\n", qPrintable(f.fileName()));
}

QByteArray readAll(const std::string& path) {
    QFile f(QString::fromStdString(path));
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

// 32 x 32: GDCM's JPEG 2000 encoder sizes its output buffer by the raw
// frame and overflows it on frames as small as 4 x 4 (seen under ASan).
Volume tinyVolume(int64_t slices) {
    Volume v(Dims{32, 32, slices});
    for (int64_t k = 0; k < slices; ++k)
        for (int64_t j = 0; j < 32; ++j)
            for (int64_t i = 0; i < 32; ++i)
                v.data()[v.grid().index(i, j, k)] = int16_t((i + j) * 8 + k * 50 - 1000);
    v.spacing = {0.7, 0.7, 1.5};
    return v;
}

void writerSeeds(const QString& out) {
    QTemporaryDir scratch;
    int n = 0;
    for (DicomTransferSyntax syntax : AllDicomTransferSyntaxes) {
        DicomWriteOptions o;
        o.syntax = syntax;
        // Through QString: "s" + std::to_string(n) trips a GCC 12 -Wrestrict false positive.
        o.fileNamePrefix = QStringLiteral("s%1").arg(++n).toStdString();
        const auto files = writeDicomSeries(tinyVolume(2), scratch.path().toStdString(), o);
        write(out, QString("writer-%1.dcm").arg(QString::fromStdString(transferSyntaxName(syntax))),
              readAll(files.front()));
    }
    DicomWriteOptions multi;
    multi.multiFrame = true;
    multi.fileNamePrefix = "multi";
    write(out, "writer-enhanced-ct.dcm", readAll(writeDicomSeries(tinyVolume(3), scratch.path().toStdString(), multi).front()));
    Volume mr = tinyVolume(3);
    for (int64_t i = 0; i < mr.voxelCount(); ++i)
        mr.data()[i] = int16_t(i % 4096 * 16 - 32768);
    mr.valueMap = {0.5, -100.0 + 0.5 * 32768.0};
    DicomWriteOptions mrOptions;
    mrOptions.modality = DicomModality::MR;
    mrOptions.storage = DicomPixelStorage::Unsigned16;
    mrOptions.multiFrame = true;
    mrOptions.perFrameRescale = true;
    mrOptions.rescaleSlope = 0.5;
    mrOptions.rescaleIntercept = -100.0;
    mrOptions.fileNamePrefix = "mr";
    write(out, "writer-enhanced-mr-per-frame-rescale.dcm",
          readAll(writeDicomSeries(mr, scratch.path().toStdString(), mrOptions).front()));
}

QByteArray nested(int depth, bool definedLengths) {
    DicomBytes b = DicomBytes::fileStart();
    b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
    for (int d = 0; d < depth; ++d) {
        const auto inner = uint32_t(20 * (depth - d - 1));
        b.header(0x0008, 0x1115, "SQ", definedLengths ? 8 + inner : 0xFFFFFFFF);
        QByteArray item("\xFE\xFF\x00\xE0", 4);
        const uint32_t length = definedLengths ? inner : 0xFFFFFFFF;
        for (int i = 0; i < 4; ++i)
            item.append(char((length >> (8 * i)) & 0xff));
        b.raw(item);
    }
    return b.bytes();
}

void badInputSeeds(const QString& out) {
    ImageSpec spec;
    spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
    const QByteArray good = ctImage(spec);
    write(out, "load-bytes-good.dcm", good);
    write(out, "bytes-truncated.dcm", good.left(good.size() - 7));
    ImageSpec overflow;
    overflow.rows = 65535;
    overflow.columns = 65535;
    overflow.frames = "2000";
    overflow.pixels = QByteArray(32, '\0'); // the header lies; the file holds 32 bytes
    write(out, "bytes-frames-overflow.dcm", ctImage(overflow));
    ImageSpec slope;
    slope.slope = "1e300";
    write(out, "bytes-huge-slope.dcm", ctImage(slope));
    ImageSpec far;
    far.position = "0\\-1.7e308\\1.7e308";
    write(out, "bytes-far-position.dcm", ctImage(far));
    ImageSpec bits;
    bits.bitsStored = 17;
    write(out, "bytes-bits-stored.dcm", ctImage(bits));
    write(out, "bytes-nested-undefined.dcm", nested(40, false));
    write(out, "bytes-nested-defined.dcm", nested(40, true));
    // Deflated: the dataset's bytes are seen only once inflated.
    write(out, "load-deflated.dcm", deflatedFile(ctDataset(spec)));
    write(out, "bytes-deflated-nested.dcm", deflatedFile(nested(100000, false).mid(DicomBytes::fileStart().bytes().size())));
    ImageSpec bomb;
    bomb.privateBlob = QByteArray(100 << 20, '\0'); // 100 MiB in ~100 kB
    write(out, "bytes-deflated-bomb.dcm", deflatedFile(ctDataset(bomb)));
    DicomBytes fake;
    fake.header(0x7FE0, 0x0010, "OW", uint32_t(spec.pixels.size()));
    fake.raw(QByteArray(spec.pixels.size(), '\x77'));
    DicomBytes tail;
    tail.element(0xFFFC, 0xFFFC, "OB", QByteArray(2, '\0') + fake.bytes());
    write(out, "load-fake-trailing-pixel-data.dcm", good + tail.bytes());
}

void dicomDirSeeds(const QString& out) {
    // fuzz_dicomdir writes IMAGES/IMG_00000.dcm and IMG_00001.dcm beside the DICOMDIR.
    write(out, "two-images", dicomDirBytes({"IMAGES\\IMG_00000.dcm", "IMAGES\\IMG_00001.dcm"}));
    write(out, "escapes", dicomDirBytes({"..\\..\\etc\\passwd", "IMAGES\\..\\..\\x", "\\IMAGES"}));
    write(out, "missing-and-long", dicomDirBytes({"IMAGES\\NOPE", std::string(300, 'A')}));
    write(out, "empty", dicomDirBytes({}));
}

QByteArray fileBytes(const QString& path) { return readAll(path.toStdString()); }

// Brick files of both shapes, whole and cut short.
void brickSeeds(const QString& out) {
    QTemporaryDir scratch;
    Volume v({40, 3, 35}); // two bricks along x and z
    for (int64_t i = 0; i < v.voxelCount(); ++i)
        v.data()[i] = int16_t(i % 3001 - 1500);
    v.valueMap = {1, -1024};
    const QString bricks = scratch.filePath("bricks.fvb");
    writeBrickFile(bricks, v, "seed");
    const QByteArray whole = fileBytes(bricks);
    write(out, "two-bricks.fvb", whole);
    write(out, "header-only.fvb", whole.left(4096));
    write(out, "truncated.fvb", whole.left(whole.size() - 100));
    Volume small({5, 4, 3});
    for (int64_t i = 0; i < small.voxelCount(); ++i)
        small.data()[i] = int16_t(i);
    const QString one = scratch.filePath("small.fvb");
    writeBrickFile(one, small, "seed");
    write(out, "small.fvb", fileBytes(one));
    const QString slabs = scratch.filePath("slabs.fvb");
    {
        SlabFileBuilder builder(slabs, slabs + ".part", v.geometry(), "seed");
        std::copy_n(v.data(), v.voxelCount(), builder.volume().data());
        builder.finish({"a note the loader kept", "another"});
    }
    write(out, "slabs-with-notes.fvb", fileBytes(slabs));
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SOURCE_DIR\n", argv[0]);
        return 1;
    }
    const QString corpus = QString::fromLocal8Bit(argv[1]) + "/tests/fuzz/corpus/";
    writerSeeds(corpus + "fuzz_dicom_file");
    badInputSeeds(corpus + "fuzz_dicom_file");
    dicomDirSeeds(corpus + "fuzz_dicomdir");
    brickSeeds(corpus + "fuzz_brick_file");
    return 0;
}
