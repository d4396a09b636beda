#include "VolumeFileReader.h"

#include <QDateTime>
#include <QElapsedTimer>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <cstring>
#include <limits>
#include <fstream>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <sys/stat.h>

using namespace fovea;

namespace {

template <typename T>
typename itk::Image<T, 3>::Pointer makeImage(const std::function<T(int, int, int)>& value) {
    using Image = itk::Image<T, 3>;
    auto image = Image::New();
    typename Image::RegionType region;
    region.SetSize({{5, 4, 3}});
    image->SetRegions(region);
    const double spacing[3] = {0.5, 0.75, 2.0};
    const double origin[3] = {-10, 20, 5};
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    typename Image::DirectionType direction;
    direction.Fill(0);
    direction(1, 0) = 1;  // i along +y
    direction(0, 1) = -1; // j along -x
    direction(2, 2) = 1;
    image->SetDirection(direction);
    image->Allocate();
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i)
                image->SetPixel({{i, j, k}}, value(i, j, k));
    return image;
}

template <typename Image> void write(const Image& image, const std::string& path) {
    auto writer = itk::ImageFileWriter<typename Image::ObjectType>::New();
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
}

// A MetaImage header from bytes; `fields` go before ElementType.
QByteArray mhaHeader(const QByteArray& fields, const QByteArray& dimSize = "4 4 2",
                     const QByteArray& type = "MET_SHORT", const QByteArray& dataFile = "LOCAL") {
    return "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = "
           "False\nDimSize = " +
           dimSize + "\n" + fields + "ElementType = " + type + "\nElementDataFile = " + dataFile +
           "\n";
}

QByteArray shorts(int count) {
    QByteArray data;
    for (int i = 0; i < count; ++i) {
        const int16_t v = int16_t(i * 10);
        data.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    return data;
}

template <typename T> QByteArray bytesOf(std::initializer_list<T> values) {
    QByteArray data;
    for (T v : values)
        data.append(reinterpret_cast<const char*>(&v), sizeof v);
    return data;
}

// Peak resident memory so far (VmHWM), in KiB.
int64_t peakRssKiB() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        int64_t kib = 0;
        if (key == "VmHWM:" && status >> kib)
            return kib;
    }
    return 0;
}

} // namespace

class TestVolumeFileReader : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    std::string path(const char* name) const { return m_dir.filePath(name).toStdString(); }

    std::string writeFile(const char* name, const QByteArray& bytes) const {
        QFile file(m_dir.filePath(name));
        if (!file.open(QIODevice::WriteOnly) || file.write(bytes) != bytes.size())
            qFatal("cannot write %s", name);
        return path(name);
    }

    // The InputError's message, or "" when the file was read.
    static QString refusal(const std::string& file) {
        try {
            readVolumeFile(file);
        } catch (const InputError& e) {
            return e.what();
        }
        return {};
    }

    static void verifyRefused(const std::string& file, const char* expected) {
        const QString message = refusal(file);
        QVERIFY2(message.contains(expected),
                 qPrintable("\"" + message + "\" lacks \"" + expected + "\""));
        QVERIFY2(!message.contains('\n'), qPrintable(message));
    }

  private slots:
    void shortMetaImageReadsExactlyWithGeometry() {
        write(makeImage<short>([](int i, int j, int k) { return short(i - 100 * j + 1000 * k); }),
              path("ct.mha"));
        const VolumeFile f = readVolumeFile(path("ct.mha"));
        const Volume& v = f.volume;
        QCOMPARE(v.dims(), (Dims{5, 4, 3}));
        QCOMPARE(v.at(4, 3, 2), int16_t(4 - 300 + 2000));
        QCOMPARE(v.valueMap, (ValueMap{1, 0}));
        QCOMPARE(v.spacing, (Vec3{0.5, 0.75, 2.0}));
        QCOMPARE(v.origin, (Vec3{-10, 20, 5}));
        QCOMPARE(v.direction.column(0), (Vec3{0, 1, 0}));
        QCOMPARE(v.direction.column(1), (Vec3{-1, 0, 0}));
        QVERIFY(f.warnings.empty());
    }

    void wideUnsignedKeepsItsRangeExactly() {
        // MR-like uint16 above 32767: shifted into int16, nothing clipped.
        write(makeImage<unsigned short>([](int i, int j, int k) {
                  return static_cast<unsigned short>(60000 + i + j + k);
              }),
              path("mr.nrrd"));
        const Volume v = readVolumeFile(path("mr.nrrd")).volume;
        QCOMPARE(v.valueMap.toValue(v.at(4, 3, 2)), 60009.0);
        QCOMPARE(v.valueMap.toValue(v.at(0, 0, 0)), 60000.0);
    }

    void fractionalFloatIsQuantisedWithAWarning() {
        write(makeImage<float>([](int i, int, int) { return float(i) * 0.1f; }), path("f.nii.gz"));
        const VolumeFile f = readVolumeFile(path("f.nii.gz"));
        QCOMPARE(f.warnings.size(), size_t(1));
        QVERIFY(std::abs(f.volume.valueMap.toValue(f.volume.at(4, 0, 0)) - 0.4) < 1e-5);
        QVERIFY(std::abs(f.volume.valueMap.toValue(f.volume.at(0, 0, 0))) < 1e-5);
    }

    // Beyond the memory budget the voxels go to the volume cache, and the
    // next read maps them with the value map and warnings the first found;
    // a rewritten data file is read again.
    void aFileBeyondTheBudgetIsCachedThenReused() {
        struct PolicyReset {
            ~PolicyReset() { setVoxelStoragePolicy({}); }
        } reset;
        QTemporaryDir cache;
        setVoxelStoragePolicy({32, cache.path().toStdString(), cache.path().toStdString()});
        write(makeImage<float>([](int i, int, int) { return float(i) * 0.1f; }), path("cached.nii.gz"));
        const VolumeFile built = readVolumeFile(path("cached.nii.gz"));
        QCOMPARE(built.cache, CacheUse::Built);
        QVERIFY(built.volume.onDisk());
        const VolumeFile reused = readVolumeFile(path("cached.nii.gz"));
        QCOMPARE(reused.cache, CacheUse::Reused);
        QCOMPARE(reused.warnings, built.warnings);
        QCOMPARE(reused.warnings.size(), size_t(1));
        QCOMPARE(reused.volume.valueMap, built.volume.valueMap);
        QCOMPARE(reused.volume.spacing, built.volume.spacing);
        QVERIFY(std::equal(built.volume.data(), built.volume.data() + built.volume.voxelCount(), reused.volume.data()));
        writeFile("c.raw", shorts(32));
        const QByteArray header = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 2\nendian: little\n"
                                  "encoding: raw\ndata file: c.raw\n";
        const std::string nhdr = writeFile("c.nhdr", header);
        QCOMPARE(readVolumeFile(nhdr).cache, CacheUse::Built);
        QCOMPARE(readVolumeFile(nhdr).cache, CacheUse::Reused);
        QByteArray changed = shorts(32);
        changed[0] = 1; // voxel (0, 0, 0) becomes 1
        writeFile("c.raw", changed);
        QFile raw(QString::fromStdString(path("c.raw")));
        QVERIFY(raw.open(QIODevice::ReadWrite)); // rewritten a minute ago, whatever the clock's grain
        QVERIFY(raw.setFileTime(QDateTime::currentDateTime().addSecs(-60), QFileDevice::FileModificationTime));
        raw.close();
        const VolumeFile again = readVolumeFile(nhdr);
        QCOMPARE(again.cache, CacheUse::Built);
        QCOMPARE(again.volume.at(0, 0, 0), int16_t(1));
    }

    void badFilesGiveOneLineErrors() {
        QVERIFY_THROWS_EXCEPTION(InputError, readVolumeFile(path("missing.mha")));
        QFile junk(m_dir.filePath("junk.nrrd"));
        QVERIFY(junk.open(QIODevice::WriteOnly));
        junk.write("this is not an image\n");
        junk.close();
        QVERIFY_THROWS_EXCEPTION(InputError, readVolumeFile(path("junk.nrrd")));
        QVERIFY(isVolumeFileName("a/B.NII.GZ"));
        QVERIFY(!isVolumeFileName("a/b.dcm"));
    }

    void byteBuiltMetaImageReads() {
        const VolumeFile f = readVolumeFile(
            writeFile("tiny.mha", mhaHeader("ElementSpacing = 1 2 3\n") + shorts(32)));
        QCOMPARE(f.volume.dims(), (Dims{4, 4, 2}));
        QCOMPARE(f.volume.at(3, 3, 1), int16_t(310));
        QCOMPARE(f.volume.spacing, (Vec3{1, 2, 3}));
        QVERIFY(f.warnings.empty());
    }

    void badSpacingIsRefused_data() {
        QTest::addColumn<QByteArray>("spacing");
        QTest::newRow("zero") << QByteArray("0 1 1");
        QTest::newRow("tiny") << QByteArray("1 1 1e-9");
    }
    void badSpacingIsRefused() {
        QFETCH(QByteArray, spacing);
        const std::string file =
            writeFile("spacing.mha", mhaHeader("ElementSpacing = " + spacing + "\n") + shorts(32));
        verifyRefused(file, "spacing along");
    }

    // MetaIO cannot parse nan or inf and teem refuses most of them or puts
    // 1 in for a NaN spacing: whichever, no non-finite geometry gets through
    // (the rule itself is tested in tst_volumechecks).
    void nonFiniteGeometryNeverReachesTheVolume_data() {
        QTest::addColumn<QByteArray>("name");
        QTest::addColumn<QByteArray>("bytes");
        const QByteArray nrrd = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 2\n";
        const QByteArray tail = "endian: little\nencoding: raw\n\n" + shorts(32);
        QTest::newRow("mha nan spacing")
            << QByteArray("a.mha") << mhaHeader("ElementSpacing = nan 1 1\n") + shorts(32);
        QTest::newRow("mha inf spacing")
            << QByteArray("b.mha") << mhaHeader("ElementSpacing = 1 inf 1\n") + shorts(32);
        QTest::newRow("nrrd nan spacing")
            << QByteArray("c.nrrd") << nrrd + "spacings: nan 1 1\n" + tail;
        QTest::newRow("nrrd inf spacing")
            << QByteArray("d.nrrd") << nrrd + "spacings: 1 inf 1\n" + tail;
        QTest::newRow("nrrd nan direction")
            << QByteArray("e.nrrd")
            << nrrd +
                   "space: left-posterior-superior\nspace directions: (nan,0,0) (0,1,0) (0,0,1)\n" +
                   tail;
    }
    void nonFiniteGeometryNeverReachesTheVolume() {
        QFETCH(QByteArray, name);
        QFETCH(QByteArray, bytes);
        const std::string file = writeFile(name.constData(), bytes);
        try {
            const Volume v = readVolumeFile(file).volume;
            for (int a = 0; a < 3; ++a) {
                QVERIFY(std::isfinite(v.spacing[a]) && v.spacing[a] > 0);
                QVERIFY(std::isfinite(norm(v.direction.column(a))));
            }
        } catch (const InputError& e) {
            QVERIFY2(!QString(e.what()).contains('\n'), e.what());
        }
    }

    void negativeSpacingIsFlippedWithAWarning() {
        const VolumeFile f = readVolumeFile(
            writeFile("neg.mha", mhaHeader("ElementSpacing = -2 1 1\n") + shorts(32)));
        QCOMPARE(f.volume.spacing, (Vec3{2, 1, 1}));
        QCOMPARE(f.volume.direction.column(0), (Vec3{-1, 0, 0}));
        QCOMPARE(f.volume.direction.column(1), (Vec3{0, 1, 0}));
        QCOMPARE(f.warnings.size(), size_t(1));
        QVERIFY(QString::fromStdString(f.warnings[0]).contains("negative"));
    }

    void badDirectionIsRefused_data() {
        QTest::addColumn<QByteArray>("matrix");
        QTest::newRow("singular") << QByteArray("1 0 0 1 0 0 0 0 1");
        QTest::newRow("zero") << QByteArray("0 0 0 0 0 0 0 0 0");
        QTest::newRow("sheared") << QByteArray("1 0 0 0.5 1 0 0 0 1");
    }
    void badDirectionIsRefused() {
        QFETCH(QByteArray, matrix);
        const std::string file =
            writeFile("dir.mha", mhaHeader("TransformMatrix = " + matrix + "\n") + shorts(32));
        verifyRefused(file, "direction matrix");
    }

    void nearlyOrthonormalDirectionIsAccepted() {
        const std::string file = writeFile(
            "near.mha", mhaHeader("TransformMatrix = 1 0.0002 0 0 1 0 0 0 1\n") + shorts(32));
        const VolumeFile f = readVolumeFile(file);
        QVERIFY(f.warnings.empty());
        const Mat3& d = f.volume.direction;
        QVERIFY(std::abs(norm(d.column(0)) - 1) < 1e-12);
        QVERIFY(std::abs(dot(d.column(0), d.column(1))) < 1e-12);
    }

    void farOriginIsRefused() {
        verifyRefused(writeFile("far.mha", mhaHeader("Offset = 1e200 0 0\n") + shorts(32)),
                      "origin");
    }

    void headerOnlyHugeVolumeIsRefusedWithoutAllocating() {
        // 197 bytes declaring 4 GiB of doubles: refused from the file size, before any buffer
        // exists.
        const std::string file =
            writeFile("bomb.mha", mhaHeader("", "1024 1024 512", "MET_DOUBLE"));
        const int64_t peakBefore = peakRssKiB();
        QElapsedTimer timer;
        timer.start();
        verifyRefused(file, "declares 536870912 voxels of 8 bytes");
        QVERIFY2(timer.elapsed() < 5000, qPrintable(QString::number(timer.elapsed()) + " ms"));
        const int64_t growth = peakRssKiB() - peakBefore;
        QVERIFY2(growth < 64 * 1024, qPrintable(QString::number(growth) + " KiB peak growth"));
    }

    void truncatedDataIsRefused() {
        verifyRefused(writeFile("short.mha", mhaHeader("") + shorts(5)), "only 10 B follow");
        // Detached data one voxel short.
        writeFile("short.raw", shorts(31));
        verifyRefused(writeFile("short.mhd", mhaHeader("", "4 4 2", "MET_SHORT", "short.raw")),
                      "only 62 B");
    }

    void dataFileMustBeARegularFileNextToTheHeader_data() {
        QTest::addColumn<QByteArray>("dataFile");
        QTest::addColumn<QString>("expected");
        QTest::newRow("/dev/zero") << QByteArray("/dev/zero") << "absolute path";
        QTest::newRow("/proc") << QByteArray("/proc/self/environ") << "absolute path";
        QTest::newRow("..") << QByteArray("../outside.raw") << "leaves the header's folder";
        QTest::newRow("inner ..") << QByteArray("sub/../../outside.raw")
                                  << "leaves the header's folder";
        QTest::newRow("missing") << QByteArray("missing.raw") << "does not exist";
        QTest::newRow("folder") << QByteArray(".") << "not a regular file";
        QTest::newRow("LIST") << QByteArray("LIST") << "lists of data files";
        QTest::newRow("pattern") << QByteArray("slice%03d.raw 1 2 1") << "patterns";
    }
    void dataFileMustBeARegularFileNextToTheHeader() {
        QFETCH(QByteArray, dataFile);
        QFETCH(QString, expected);
        const std::string file =
            writeFile("ext.mhd", mhaHeader("", "4 4 2", "MET_SHORT", dataFile));
        verifyRefused(file, qPrintable(expected));
    }

    void fifoDataFileIsRefusedWithoutBlocking() {
        const QByteArray fifo = QFile::encodeName(m_dir.filePath("fifo.raw"));
        QCOMPARE(::mkfifo(fifo.constData(), 0600), 0);
        QElapsedTimer timer;
        timer.start();
        verifyRefused(writeFile("fifo.mhd", mhaHeader("", "4 4 2", "MET_SHORT", "fifo.raw")),
                      "not a regular file");
        verifyRefused(writeFile("fifo.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 2\n"
                                             "encoding: raw\ndata file: fifo.raw\n"),
                      "not a regular file");
        QVERIFY(timer.elapsed() < 5000);
    }

    void detachedNrrdReadsItsDataFile() {
        writeFile("vol.raw", shorts(32));
        const QByteArray header =
            "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 2\n"
            "space: left-posterior-superior\nspace directions: (1,0,0) (0,2,0) (0,0,3)\n"
            "space origin: (1,2,3)\nendian: little\nencoding: raw\n";
        const VolumeFile f = readVolumeFile(writeFile("vol.nhdr", header + "data file: vol.raw\n"));
        QCOMPARE(f.volume.at(3, 3, 1), int16_t(310));
        QCOMPARE(f.volume.spacing, (Vec3{1, 2, 3}));
        verifyRefused(writeFile("zero.nhdr", header + "data file: /dev/zero\n"), "absolute path");
        verifyRefused(writeFile("up.nhdr", header + "datafile: ../vol.raw\n"),
                      "leaves the header's folder");
        writeFile("half.raw", shorts(16));
        verifyRefused(writeFile("half.nhdr", header + "data file: half.raw\n"), "only 32 B");
        // Attached data after the blank line, one voxel short.
        verifyRefused(writeFile("attached.nrrd", header + "\n" + shorts(31)), "only 62 B");
    }

    void valuesNearTheDoubleRangeAreRefused() {
        const QByteArray data = bytesOf<double>({-1.7e308, 1.7e308, 0, 1});
        const std::string file = writeFile("wide.mha", mhaHeader("", "2 2 1", "MET_DOUBLE") + data);
        verifyRefused(file, "values span more than a double can represent");
        // One huge value alone is a finite shift.
        const QByteArray flat = bytesOf<double>({1.7e308, 1.7e308, 1.7e308, 1.7e308});
        const Volume v =
            readVolumeFile(writeFile("flat.mha", mhaHeader("", "2 2 1", "MET_DOUBLE") + flat))
                .volume;
        QVERIFY(std::isfinite(v.valueMap.offset));
        QCOMPARE(v.valueMap.toValue(v.at(1, 1, 0)), 1.7e308);
        // A wide but representable quantised range keeps a finite map.
        const QByteArray broad = bytesOf<double>({-8e307, 8e307, 0.5, 1});
        const Volume b =
            readVolumeFile(writeFile("broad.mha", mhaHeader("", "2 2 1", "MET_DOUBLE") + broad))
                .volume;
        QVERIFY(std::isfinite(b.valueMap.scale) && std::isfinite(b.valueMap.toValue(32767)));
    }

    void compressedDataBeyondDeflatesRatioIsRefused() {
        // 1 GiB of shorts cannot come out of 100 bytes of zlib data.
        const std::string file =
            writeFile("zip.mha",
                      mhaHeader("CompressedData = True\nCompressedDataSize = 100\n", "1024 1024 512") +
                          QByteArray(100, 'x'));
        verifyRefused(file, "cannot expand to more than");
    }

    // Finding 17: without a field it requires, MetaIO read on past
    // ElementDataFile into the data, where a 260-byte "line" overflowed its
    // strcpy; NDims, DimSize and ElementType must come before it.
    void metaImageEssentialsComeFirst() {
        const QByteArray tail = "ElementDataFile = LOCAL\n" + QByteArray(260, 'E') + "\n" + shorts(40);
        verifyRefused(writeFile("notype.mha", "ObjectType = Image\nNDims = 3\nDimSize = 5 4 2\n" + tail),
                      "no ElementType before ElementDataFile");
        verifyRefused(writeFile("nosize.mha", "ObjectType = Image\nNDims = 3\nElementType = MET_SHORT\n" + tail),
                      "no DimSize before ElementDataFile");
        verifyRefused(writeFile("nodims.mha", "ObjectType = Image\nDimSize = 5 4 2\nElementType = MET_SHORT\n" + tail),
                      "no NDims before ElementDataFile");
    }

    // Finding 16: without CompressedDataSize MetaIO sized its read from the
    // stream and asked for 2^63 - 1 bytes; the size is required, and must fit.
    void compressedDataNeedsItsSize() {
        verifyRefused(writeFile("nosize.mha", mhaHeader("CompressedData = True\n", "2 2 1") + QByteArray(8, 'x')),
                      "without CompressedDataSize");
        verifyRefused(writeFile("big.mha", mhaHeader("CompressedData = True\nCompressedDataSize = 9\n", "2 2 1") +
                                               QByteArray(8, 'x')),
                      "does not fit the 8 bytes");
    }

    void niftiWithTooLittleDataIsRefused() {
        write(makeImage<short>([](int i, int, int) { return short(i); }), path("ok.nii"));
        QVERIFY(readVolumeFile(path("ok.nii")).volume.dims() == (Dims{5, 4, 3}));
        QFile whole(m_dir.filePath("ok.nii"));
        QVERIFY(whole.open(QIODevice::ReadOnly));
        const QByteArray bytes = whole.readAll();
        verifyRefused(writeFile("cut.nii", bytes.left(bytes.size() - 2)), "only 118 B follow");
    }

    // A 300-byte key overflowed MetaIO's 255-byte field buffer (strcpy;
    // found by fuzz_volume_header): such lines are refused before MetaIO.
    void overlongMetaImageLinesAreRefused() {
        const QByteArray line = QByteArray(300, 'B') + " = 1\n";
        verifyRefused(writeFile("long.mha", "ObjectType = Image\nNDims = 2\n" + line + "DimSize = 2 2\n"
                                            "ElementType = MET_SHORT\nElementDataFile = LOCAL\n" + QByteArray(8, '\0')),
                      "longer than 250 bytes");
    }

    // MetaIO reads keys as C strings: "NDims\0\0f = 1e20" was NDims 1e20 to
    // it and no NDims to the count check (a fuzz timeout): NUL bytes in a
    // header line are refused.
    void metaImageHeaderLinesWithNulAreRefused() {
        const QByteArray line = QByteArray("NDims\0\0f = 1e20\n", 17);
        verifyRefused(writeFile("nul.mha", "ObjectType = Image\n" + line + "DimSize = 2 2\n"
                                           "ElementType = MET_SHORT\nElementDataFile = LOCAL\n" + QByteArray(8, '\0')),
                      "NUL byte");
    }

    // MetaIO read a huge NDims' worth of values for each array field, one by
    // one past the end of the header (a fuzz timeout): refused first.
    void metaImageCountsAreCheckedBeforeMetaIo() {
        for (const char* line : {"NDims = 777777777777\n", "NDims = 4\n", "ElementNumberOfChannels = 1000000000\n"}) {
            const QByteArray header = QByteArray("ObjectType = Image\n") + line +
                                      "DimSize = 2 2 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
            verifyRefused(writeFile("count.mha", header + QByteArray(8, '\0')), "is not supported");
        }
    }

    // A NaN in the NIfTI quaternion or sform reached VNL's SVD inside ITK,
    // which aborts the process (found by fuzz_volume_header): refused first.
    void niftiNonFiniteOrientationIsRefusedBeforeItk() {
        write(makeImage<short>([](int i, int, int) { return short(i); }), path("orient.nii"));
        QFile whole(m_dir.filePath("orient.nii"));
        QVERIFY(whole.open(QIODevice::ReadOnly));
        const QByteArray bytes = whole.readAll();
        const float nan = std::numeric_limits<float>::quiet_NaN();
        const float huge = 3e38f; // finite: VNL's SVD never converged on it
        for (float value : {nan, huge})
            for (int at : {80, 256, 268, 280, 312}) { // pixdim[1], quatern_b, qoffset_x, srow_x[0], srow_z[0]
                QByteArray bad = bytes;
                std::memcpy(bad.data() + at, &value, sizeof value);
                verifyRefused(writeFile("nan.nii", bad), "out-of-range values");
            }
    }
};

QTEST_GUILESS_MAIN(TestVolumeFileReader)
#include "tst_volumefilereader.moc"
