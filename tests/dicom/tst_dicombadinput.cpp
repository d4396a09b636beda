// Bad input built byte by byte: every case gives a specific error or
// warning, and none crashes, hangs or reads out of bounds (run under ASan).
#include "DicomBytes.h"
#include "DicomLoader.h"
#include "DicomPrefix.h"
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "ParallelRows.h"
#include "DicomGeometry.h"

#include <QElapsedTimer>
#include <QFileInfo>

#include <sys/stat.h>

#include <QDir>
#include <QTemporaryDir>

using namespace fovea;
using namespace fovea::test;

class TestDicomBadInput : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    int m_count = 0;

    QString save(const QByteArray& bytes, const QString& name = {}) {
        const QString path = m_dir.filePath(name.isEmpty() ? QString("f%1.dcm").arg(++m_count) : name);
        QFile f(path);
        if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size())
            qFatal("cannot write %s", qPrintable(path));
        return path;
    }
    QString folder() {
        const QString path = m_dir.filePath(QString("d%1").arg(++m_count));
        QDir().mkpath(path);
        return path;
    }

    // The reason openDicom gives, or "" when it loads.
    static std::string loadError(const QString& path) {
        try {
            openDicom(path.toStdString());
        } catch (const InputError& e) {
            return e.what();
        }
        return {};
    }
    static std::string skipReason(const QByteArray& bytes, TestDicomBadInput& self) {
        return readDicomHeader(self.save(bytes).toStdString()).skipReason;
    }

    static bool contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }
    // Starts the peak resident set (VmHWM) afresh from the current one.
    static void resetPeakRss() {
        QFile clear("/proc/self/clear_refs");
        if (clear.open(QIODevice::WriteOnly))
            clear.write("5");
    }
    // The peak resident set since the last reset (VmHWM), in bytes.
    static int64_t peakRss() {
        QFile status("/proc/self/status");
        if (!status.open(QIODevice::ReadOnly))
            return 0;
        for (const QByteArray& line : status.readAll().split('\n'))
            if (line.startsWith("VmHWM:"))
                return line.mid(6).trimmed().split(' ').front().toLongLong() * 1024;
        return 0;
    }
    QString writeDicomDir(const QString& dir, std::initializer_list<std::string> ids) {
        return save(dicomDirBytes(ids), QFileInfo(dir).fileName() + "/DICOMDIR");
    }
    static bool anyWarning(const std::vector<std::string>& warnings, const char* part) {
        return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) { return contains(w, part); });
    }

  private slots:
    void validByteBuiltImageLoads() {
        ImageSpec spec;
        spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, uint16_t(-5)});
        const DicomVolume v = openDicom(save(ctImage(spec)).toStdString());
        QCOMPARE(v.volume.dims(), (Dims{4, 4, 1}));
        QCOMPARE(v.volume.at(3, 3, 0), int16_t(-5));
        QVERIFY(anyWarning(v.warnings, "single slice"));
    }

    void emptyAndNonDicomFiles() {
        const QString empty = save({});
        QCOMPARE(loadError(empty), empty.toStdString() + ": empty file");
        QVERIFY(contains(loadError(save("just some text, not an image\n")), "not a DICOM file"));
        QVERIFY(contains(loadError(save(QByteArray(132, 'x'))), "not a DICOM file"));
        QVERIFY(contains(loadError(save(QByteArray(128, '\0') + "DICM")), ": "));
    }

    void truncationAtManyOffsets() {
        const QByteArray whole = ctImage(ImageSpec{});
        QVERIFY(loadError(save(whole)).empty());
        for (int cut = 1; cut < whole.size(); cut += (cut < 140 ? 1 : 3)) {
            const std::string error = loadError(save(whole.left(cut), "cut.dcm"));
            QVERIFY2(!error.empty(), qPrintable(QString("truncated at %1 of %2 loaded").arg(cut).arg(whole.size())));
        }
    }

    void elementLengthPastTheEnd() {
        DicomBytes b = DicomBytes::fileStart();
        b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        b.header(0x0010, 0x0010, "UT", 0x7FFFFFF0).raw("Phantom");
        const std::string reason = skipReason(b.bytes(), *this);
        QVERIFY2(contains(reason, "truncated") || contains(reason, "damaged"), reason.c_str());
        // Pixel data that claims more bytes than the file holds.
        ImageSpec spec;
        spec.declaredPixelLength = 0x7FFFFFF0;
        const std::string error = loadError(save(ctImage(spec)));
        QVERIFY2(contains(error, "truncated") || contains(error, "damaged"), error.c_str());
    }

    void bitsStoredAboveBitsAllocated() {
        ImageSpec spec;
        spec.bitsStored = 17;
        QCOMPARE(skipReason(ctImage(spec), *this), std::string("BitsStored 17 exceeds BitsAllocated 16"));
        spec.bitsStored = 12;
        spec.highBit = 15;
        QVERIFY(skipReason(ctImage(spec), *this).empty()); // top-aligned 12 bits are legal
        spec.highBit = 16;
        QVERIFY(contains(skipReason(ctImage(spec), *this), "HighBit 16 does not fit"));
        spec = {};
        spec.bitsAllocated = 32;
        QVERIFY(contains(skipReason(ctImage(spec), *this), "BitsAllocated 32 is not supported"));
    }

    void rowsColumnsFramesOverflow32Bits() {
        ImageSpec spec;
        spec.rows = 65535;
        spec.columns = 65535;
        spec.frames = "3";
        spec.pixels = QByteArray(32, '\0');
        // Rejected on sizes before any allocation; the reason names them.
        QVERIFY(contains(skipReason(ctImage(spec), *this), "a frame of 65535x65535 pixels is too large"));
        spec.rows = 32768;
        spec.columns = 32768;
        spec.bitsAllocated = spec.bitsStored = 8;
        spec.highBit = 7;
        spec.frames = "5"; // 5 GiB: past what 32 bits (and a pixel data element) can hold
        QVERIFY(contains(skipReason(ctImage(spec), *this), "(32768x32768x5) needs 5368709120 bytes"));
        spec.frames = "-1";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "NumberOfFrames -1 is invalid"));
        spec.frames = "lots";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "NumberOfFrames"));
    }

    void pixelDataShorterThanHeader() {
        ImageSpec spec;
        spec.rows = 16;
        spec.columns = 16;
        spec.pixels = QByteArray(100, '\0');
        QCOMPARE(skipReason(ctImage(spec), *this),
                 std::string("pixel data holds 100 bytes but Rows x Columns x Frames (16x16x1) needs 512"));
    }

    void inconsistentSliceSizesSplitTheSeries() {
        const QString dir = folder();
        for (int i = 0; i < 3; ++i) {
            ImageSpec spec;
            spec.instance = i + 1;
            spec.position = "0\\0\\" + QByteArray::number(i);
            save(ctImage(spec), QString("d%1/a%2.dcm").arg(m_count).arg(i));
        }
        ImageSpec odd;
        odd.rows = 8;
        odd.instance = 9;
        save(ctImage(odd), QString("d%1/odd.dcm").arg(m_count));
        const DicomScan scan = scanDicom(dir.toStdString());
        QCOMPARE(scan.series.size(), size_t(2));
        QCOMPARE(scan.series[0].geometry.dims, (Dims{4, 4, 3}));
        QVERIFY(anyWarning(scan.series[0].warnings, "holds images of different size"));
        QCOMPARE(scan.series[1].uid, ImageSpec{}.seriesUid.toStdString() + ":2");
        QCOMPARE(openDicom(dir.toStdString()).volume.dims(), (Dims{4, 4, 3}));
    }

    void nanOrEmptyOrientation() {
        ImageSpec spec;
        spec.orientation = "NaN\\0\\0\\0\\1\\0";
        QCOMPARE(skipReason(ctImage(spec), *this), std::string("ImageOrientationPatient is missing or not 6 finite numbers"));
        spec.orientation = "";
        QCOMPARE(skipReason(ctImage(spec), *this), std::string("ImageOrientationPatient is missing or not 6 finite numbers"));
        spec.orientation = "1\\0\\0\\1\\0\\0";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "not two orthogonal unit vectors"));
        spec.orientation = "1\\0\\0\\0\\1\\0\\5";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "ImageOrientationPatient"));
        spec = {};
        spec.position = "inf\\0\\0";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "ImagePositionPatient"));
    }

    void signExtensionMaskingAndPadding() {
        ImageSpec spec;
        spec.bitsStored = 12;
        spec.highBit = 11;
        spec.paddingValue = 0xF800; // SS -2048, the stored value of 12-bit 0x800
        // Junk above bit 11 must be masked off; 0xF800 and 0x0800 both hold -2048.
        spec.pixels = words16({0x0001, 0xA7FF, 0x0FFF, 0xF801, 0x0800, 0xF800, 0x0000, 0x0000,
                               0, 0, 0, 0, 0, 0, 0, 0});
        const DicomVolume v = openDicom(save(ctImage(spec)).toStdString());
        QCOMPARE(v.volume.at(0, 0, 0), int16_t(1));
        QCOMPARE(v.volume.at(1, 0, 0), int16_t(2047));
        QCOMPARE(v.volume.at(2, 0, 0), int16_t(-1));
        QCOMPARE(v.volume.at(3, 0, 0), int16_t(-2047));
        QCOMPARE(v.volume.at(0, 1, 0), int16_t(-1000)); // padding becomes air
        QCOMPARE(v.volume.at(1, 1, 0), int16_t(-1000));
    }

    void unsignedAbove32767KeepsItsRange() {
        ImageSpec spec;
        spec.pixelRepresentation = 0;
        spec.pixels = words16({0, 65535, 40000, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
        const DicomVolume v = openDicom(save(ctImage(spec)).toStdString());
        QCOMPARE(v.volume.valueMap.toValue(v.volume.at(1, 0, 0)), 65535.0);
        QCOMPARE(v.volume.valueMap.toValue(v.volume.at(2, 0, 0)), 40000.0);
        QCOMPARE(v.volume.valueMap.toValue(v.volume.at(3, 0, 0)), 7.0);
    }

    // Fractional rescale (as in PET or MR): the stored values are kept exactly
    // under the map slope x stored + intercept, shifted into int16.
    void fractionalRescaleIsExact() {
        ImageSpec spec;
        spec.pixelRepresentation = 0;
        spec.slope = "0.5";
        spec.intercept = "0.25";
        spec.pixels = words16({0, 65535, 3, 40001, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
        const DicomVolume v = openDicom(save(ctImage(spec)).toStdString());
        const ValueMap map = v.volume.valueMap;
        QCOMPARE(map.toValue(v.volume.at(0, 0, 0)), 0.25);
        QCOMPARE(map.toValue(v.volume.at(1, 0, 0)), 32767.75);
        QCOMPARE(map.toValue(v.volume.at(2, 0, 0)), 1.75);
        QCOMPARE(map.toValue(v.volume.at(3, 0, 0)), 20000.75);
        QVERIFY(!anyWarning(v.warnings, "quantised"));
        spec.slope = "0";
        QVERIFY(contains(skipReason(ctImage(spec), *this), "slope is zero"));
    }

    // GDCM asserts (the process aborts) on a photometric interpretation it
    // does not know (found by fuzz_dicom_file): refused at the header.
    void unknownPhotometricInterpretationIsRefused() {
        QByteArray bytes = ctImage(ImageSpec{});
        const qsizetype at = bytes.indexOf("MONOCHROME2 ");
        QVERIFY(at > 0);
        bytes.replace(at, 12, "PALETTE COL ");
        QVERIFY(contains(skipReason(bytes, *this), "PhotometricInterpretation PALETTE COL is not supported"));
        const QString j2k = save(encapsulated("1.2.840.10008.1.2.4.90", QByteArray("\xFF\x4F\xFF\x51", 4))
                                     .replace("MONOCHROME2 ", "XYZ         "));
        QVERIFY(contains(loadError(j2k), "PhotometricInterpretation XYZ"));
    }

    void nonImageObjectsAreSkipped() {
        DicomBytes sr = DicomBytes::fileStart("1.2.840.10008.5.1.4.1.1.88.11");
        sr.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.88.11");
        sr.str(0x0020, 0x000E, "UI", "1.2.3");
        QVERIFY(contains(skipReason(sr.bytes(), *this), "not an image (BasicTextSRStorage)"));
        ImageSpec spec;
        QByteArray noPixels = ctImage(spec);
        noPixels.chop(int(4 * 4 * 2 + 12));
        QCOMPARE(skipReason(noPixels, *this), std::string("no pixel data"));
    }

    void dicomDirNeverLeavesItsFolder() {
        const QString dir = folder();
        save(ctImage(ImageSpec{}), QString("d%1/IMG1").arg(m_count));
        save(ctImage(ImageSpec{}), "SECRET"); // one level up, must not be reached
        const QString dicomDir =
            writeDicomDir(dir, {"..\\SECRET", "IMG1", "\\IMG1", "SUB\\..\\..\\SECRET"});
        const DicomScan scan = scanDicom(dicomDir.toStdString());
        QCOMPARE(scan.series.size(), size_t(1));
        QCOMPARE(scan.series[0].files.size(), size_t(1));
        QVERIFY(scan.series[0].files[0].path.find("SECRET") == std::string::npos);
        QCOMPARE(scan.skipped.size(), size_t(3));
        for (const SkippedFile& s : scan.skipped)
            QVERIFY2(contains(s.reason, "DICOMDIR file ID"), s.reason.c_str());
    }

    void missingSliceTiltAndMixedSeriesFromTheWriter() {
        const QString dir = folder();
        const Volume phantom = smallPhantom(10);
        DicomWriteOptions gap;
        gap.omitSlice = 4;
        gap.shuffleFileNames = true;
        writeDicomSeries(phantom, dir.toStdString(), gap);
        DicomWriteOptions tilted;
        tilted.fileNamePrefix = "tilt";
        tilted.gantryTiltDegrees = 15;
        tilted.description = "tilted";
        writeDicomSeries(smallPhantom(6), dir.toStdString(), tilted);
        const DicomScan scan = scanDicom(dir.toStdString());
        QCOMPARE(scan.series.size(), size_t(2));
        const DicomSeries* chosen = chooseSeries(scan, {});
        QVERIFY(chosen && chosen->geometry.dims.z == 10);
        QVERIFY(anyWarning(chosen->warnings, "1 slice(s) missing"));
        const DicomVolume loaded = loadDicomSeries(*chosen);
        // The missing slice is the blend of its neighbours.
        const int16_t expected = int16_t(std::lround(0.5 * phantom.at(20, 30, 3) + 0.5 * phantom.at(20, 30, 5)));
        QCOMPARE(loaded.volume.at(20, 30, 4), expected);
        QCOMPARE(loaded.volume.at(20, 30, 5), phantom.at(20, 30, 5));
        const DicomSeries* tilt = chooseSeries(scan, scan.series[0].uid == chosen->uid ? scan.series[1].uid
                                                                                    : scan.series[0].uid);
        QVERIFY(tilt && anyWarning(tilt->warnings, "gantry tilt of 15.00 degrees"));
    }

    // The dataset of a valid image with its pixel data encapsulated in the
    // given transfer syntax: empty offset table, one fragment of `fragment`.
    static QByteArray encapsulated(const char* transferSyntax, const QByteArray& fragment) {
        DicomBytes b = DicomBytes::fileStart("1.2.840.10008.5.1.4.1.1.2", transferSyntax);
        const QByteArray image = ctImage(ImageSpec{});
        const qsizetype dataStart = image.indexOf(QByteArray("\x08\x00\x16\x00", 4));
        const qsizetype pixelStart = image.lastIndexOf(QByteArray("\xE0\x7F\x10\x00", 4));
        b.raw(image.mid(dataStart, pixelStart - dataStart));
        b.header(0x7FE0, 0x0010, "OB", 0xFFFFFFFF);
        b.raw(QByteArray("\xFE\xFF\x00\xE0\0\0\0\0", 8));
        QByteArray item("\xFE\xFF\x00\xE0", 4);
        const auto n = uint32_t(fragment.size());
        for (int i = 0; i < 4; ++i)
            item.append(char((n >> (8 * i)) & 0xff));
        b.raw(item + fragment);
        b.raw(QByteArray("\xFE\xFF\xDD\xE0\0\0\0\0", 8));
        return b.bytes();
    }

    void unsupportedTransferSyntaxIsNamed() {
        const QByteArray mpeg = encapsulated("1.2.840.10008.1.2.4.100", QByteArray(16, '\0'));
        QVERIFY(contains(skipReason(mpeg, *this), "unsupported transfer syntax MPEG2"));
    }

    void brokenJpeg2000FailsCleanly() {
        const QByteArray j2k = encapsulated("1.2.840.10008.1.2.4.90", QByteArray("\xFF\x4F\xFF\x51", 4));
        const std::string error = loadError(save(j2k));
        QVERIFY2(contains(error, "JPEG 2000"), error.c_str());
    }

    // A JPEG 2000 code stream's SIZ marker segment (big-endian), for a
    // width x height image of `components` components of `bits` bits.
    static QByteArray siz(uint32_t width, uint32_t height, int components, int bits) {
        QByteArray b("\xFF\x4F\xFF\x51", 4);
        auto u16 = [&b](uint32_t v) { b.append(char(v >> 8)).append(char(v & 0xff)); };
        auto u32 = [&](uint32_t v) { u16(v >> 16); u16(v & 0xffff); };
        u16(38 + 3 * uint32_t(components));
        u16(0);
        for (uint32_t v : {width, height, 0u, 0u, width, height, 0u, 0u})
            u32(v);
        u16(uint32_t(components));
        for (int c = 0; c < components; ++c)
            b.append(char(0x80 | (bits - 1))).append('\x01').append('\x01');
        return b + QByteArray(64, '\0');
    }

    // GDCM writes what the code stream's SIZ says into a buffer sized from
    // the header: a larger stream overran it (a segfault found by
    // fuzz_dicom_file). The header check refuses the file first.
    void aJpeg2000StreamOfAnotherSizeIsRefused_data() {
        QTest::addColumn<QByteArray>("stream");
        QTest::addColumn<QString>("reason");
        const ImageSpec spec;
        QTest::newRow("wider") << siz(2080, uint32_t(spec.rows), 1, 16) << "JPEG 2000 image of 2080x";
        QTest::newRow("taller") << siz(uint32_t(spec.columns), 999, 1, 16) << "but Columns x Rows is";
        QTest::newRow("colour") << siz(uint32_t(spec.columns), uint32_t(spec.rows), 3, 8) << "3 components";
        QTest::newRow("deeper") << siz(uint32_t(spec.columns), uint32_t(spec.rows), 1, 24) << "24-bit JPEG 2000";
    }
    void aJpeg2000StreamOfAnotherSizeIsRefused() {
        QFETCH(QByteArray, stream);
        QFETCH(QString, reason);
        const QByteArray file = encapsulated("1.2.840.10008.1.2.4.90", stream);
        const std::string why = skipReason(file, *this);
        QVERIFY2(contains(why, reason.toUtf8().constData()), why.c_str());
    }

    // GDCM reads the meta header again with its own rule for non-standard
    // VRs (a 4-byte length) and zero-filled gigabytes (a fuzz timeout):
    // such an element there, too, keeps a JPEG 2000 file from GDCM.
    void aNonStandardVrInTheMetaHeaderKeepsJpeg2000FromGdcm() {
        QByteArray file = encapsulated("1.2.840.10008.1.2.4.90", siz(4, 4, 1, 16));
        const qsizetype at = file.indexOf(QByteArray("\x02\x00\x02\x00UI", 6));
        QVERIFY(at > 0);
        file[at + 4] = 'd';
        file[at + 5] = 'r';
        const std::string why = skipReason(file, *this);
        QVERIFY2(contains(why, "non-standard VR"), why.c_str());
    }

    // GDCM reads the fragments again up to the sequence delimiter and
    // asserts that its length is 0 (an abort found by fuzz_dicom_file, where
    // DCMTK had taken a delimiter of length 0xFC000000): such a file, or one
    // without its delimiter, never reaches GDCM.
    void aJpeg2000SequenceDelimiterMustBeExact_data() {
        QTest::addColumn<QByteArray>("delimiter");
        QTest::addColumn<QString>("reason");
        QTest::newRow("length") << QByteArray("\xFE\xFF\xDD\xE0\0\0\0\xFC", 8) << "a length of 4227858432 bytes";
        QTest::newRow("missing") << QByteArray() << "elimit"; // DCMTK's words or ours
    }
    void aJpeg2000SequenceDelimiterMustBeExact() {
        QFETCH(QByteArray, delimiter);
        QFETCH(QString, reason);
        QByteArray file = encapsulated("1.2.840.10008.1.2.4.90", siz(4, 4, 1, 16));
        QVERIFY(file.endsWith(QByteArray("\xFE\xFF\xDD\xE0\0\0\0\0", 8)));
        file.chop(8);
        const std::string why = skipReason(file + delimiter, *this);
        QVERIFY2(contains(why, reason.toUtf8().constData()), why.c_str());
    }

    // GDCM asserts when an attribute it reads has another VR than its
    // dictionary's (BitsStored as UI: an abort found by fuzz_dicom_file).
    void aJpeg2000FileWithAPublicElementOfTheWrongVrIsRefused() {
        QByteArray file = encapsulated("1.2.840.10008.1.2.4.90", siz(4, 4, 1, 16));
        const qsizetype at = file.indexOf(QByteArray("\x28\x00\x01\x01US", 6));
        QVERIFY(at > 0);
        file[at + 4] = 'U';
        file[at + 5] = 'I';
        const std::string why = skipReason(file, *this);
        QVERIFY2(contains(why, "(0028,0101) has VR UI instead of US"), why.c_str());
    }

    // DCMTK's RLE decoder follows the header's segment offsets unchecked
    // (an offset of 3.6e9 in a small fragment: a segfault found by
    // fuzz_dicom_file). The header must fit the fragment and the samples.
    static QByteArray rleHeader(std::initializer_list<uint32_t> words, int payload) {
        QByteArray b(64, '\0');
        int i = 0;
        for (uint32_t w : words) {
            for (int k = 0; k < 4; ++k)
                b[4 * i + k] = char((w >> (8 * k)) & 0xff);
            ++i;
        }
        return b + QByteArray(payload, '\x01');
    }
    void rleSegmentsMustLieInsideTheirFragment_data() {
        QTest::addColumn<QByteArray>("fragment");
        QTest::addColumn<QString>("reason");
        QTest::newRow("offset past the fragment") << rleHeader({2, 64, 3590324416u}, 64) << "segment 2 starts at byte 3590324416";
        QTest::newRow("first not at 64") << rleHeader({2, 60, 80}, 64) << "segment 1 starts at byte 60";
        QTest::newRow("out of order") << rleHeader({2, 64, 64}, 64) << "segment 2 starts at byte 64";
        QTest::newRow("segment count") << rleHeader({3, 64, 80, 96}, 64) << "holds 3 segments; 2 are needed";
        QTest::newRow("no header") << QByteArray(20, '\0') << "shorter than its 64-byte header";
    }
    void rleSegmentsMustLieInsideTheirFragment() {
        QFETCH(QByteArray, fragment);
        QFETCH(QString, reason);
        const std::string why = skipReason(encapsulated("1.2.840.10008.1.2.5", fragment), *this);
        QVERIFY2(contains(why, reason.toUtf8().constData()), why.c_str());
    }

    void trailingElementAfterPixelDataStillLoads() {
        ImageSpec spec;
        spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
        DicomBytes tail;
        tail.element(0xFFFC, 0xFFFC, "OB", QByteArray(6, '\0')); // DataSetTrailingPadding
        const DicomVolume v = openDicom(save(ctImage(spec) + tail.bytes()).toStdString());
        QCOMPARE(v.volume.at(3, 3, 0), int16_t(15));
        QCOMPARE(readDicomHeader(m_dir.filePath(QString("f%1.dcm").arg(m_count)).toStdString()).header.pixelDataOffset,
                 int64_t(-1)); // read through DCMTK, not at a guessed offset
    }

    // Compressed streams with garbage in them (and RLE segment offsets past
    // the fragment) fail with an error or decode to something; never crash.
    void corruptedCompressedFramesFailCleanly_data() {
        QTest::addColumn<int>("syntax");
        QTest::newRow("jpeg-lossless") << int(DicomTransferSyntax::JpegLossless);
        QTest::newRow("jpeg-ls-lossless") << int(DicomTransferSyntax::JpegLsLossless);
        QTest::newRow("rle") << int(DicomTransferSyntax::Rle);
        QTest::newRow("jpeg2000-lossless") << int(DicomTransferSyntax::Jpeg2000Lossless);
    }
    void corruptedCompressedFramesFailCleanly() {
        QFETCH(int, syntax);
        const QString dir = folder();
        DicomWriteOptions options;
        options.syntax = DicomTransferSyntax(syntax);
        const auto files = writeDicomSeries(smallPhantom(1), dir.toStdString(), options);
        QFile f(QString::fromStdString(files.front()));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QByteArray whole = f.readAll();
        // The first fragment follows the (empty or short) offset table item.
        const qsizetype pixels = whole.lastIndexOf(QByteArray("\xE0\x7F\x10\x00", 4));
        const qsizetype table = whole.indexOf(QByteArray("\xFE\xFF\x00\xE0", 4), pixels);
        const auto tableLength = qsizetype(uint8_t(whole[table + 4]) | (uint8_t(whole[table + 5]) << 8));
        const qsizetype fragment = table + 8 + tableLength + 8;
        QVERIFY(pixels > 0 && table > pixels && fragment < whole.size());
        int failures = 0;
        for (qsizetype at = fragment; at < whole.size() - 8; at += 97) {
            QByteArray bad = whole;
            for (int i = 0; i < 8; ++i)
                bad[at + i] = char(0xFF - i);
            failures += loadError(save(bad, "corrupt.dcm")).empty() ? 0 : 1;
        }
        if (DicomTransferSyntax(syntax) == DicomTransferSyntax::Rle) {
            QByteArray bad = whole;
            for (int i = 4; i < 64; ++i)
                bad[fragment + i] = char(0xF0);
            // Segment offsets past the fragment: refused at the header, before DCMTK decodes.
            const std::string error = loadError(save(bad, "corrupt.dcm"));
            QVERIFY2(contains(error, "outside its"), error.c_str());
        }
        qInfo("%d corrupted variants were refused", failures);
    }

    // Deeply nested sequences (undefined lengths) before the image data.
    void deepSequenceNestingFailsCleanly() {
        DicomBytes b = DicomBytes::fileStart();
        b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        const int depth = qEnvironmentVariableIntValue("FOVEA_NESTING_DEPTH") > 0
                              ? qEnvironmentVariableIntValue("FOVEA_NESTING_DEPTH") : 100000;
        for (int i = 0; i < depth; ++i) {
            b.header(0x0008, 0x1115, "SQ", 0xFFFFFFFF);
            b.raw(QByteArray("\xFE\xFF\x00\xE0\xFF\xFF\xFF\xFF", 8));
        }
        QCOMPARE(skipReason(b.bytes(), *this), std::string("sequences nested deeper than 32 levels"));
    }

    // A deflated image loads: the nesting scan inflates what DCMTK will.
    void aDeflatedImageLoads() {
        ImageSpec spec;
        spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
        const QString path = save(deflatedFile(ctDataset(spec)));
        QCOMPARE(readDicomHeader(path.toStdString()).skipReason, std::string());
        QCOMPARE(openDicom(path.toStdString()).volume.at(3, 3, 0), int16_t(15));
    }

    // Deflate hides the nesting from the file's bytes: it segfaulted in
    // DCMTK's recursive parser while a plain copy was refused.
    void deepNestingInsideADeflatedDatasetFailsCleanly() {
        DicomBytes nested;
        nested.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        for (int i = 0; i < 100000; ++i) {
            nested.header(0x0008, 0x1115, "SQ", 0xFFFFFFFF);
            nested.raw(QByteArray("\xFE\xFF\x00\xE0\xFF\xFF\xFF\xFF", 8));
        }
        const QByteArray bytes = deflatedFile(nested.bytes());
        QVERIFY(bytes.size() < 100000);
        QCOMPARE(skipReason(bytes, *this), std::string("sequences nested deeper than 32 levels"));
        QVERIFY(contains(loadError(save(bytes)), "nested deeper"));
    }

    // 100 MiB of a private value packed into ~100 kB: refused by its
    // inflated size before DCMTK holds it (it took 1 GiB from 1 MB).
    void aDeflatedDatasetInflatingPastTheLimitIsRefused() {
        ImageSpec spec;
        spec.privateBlob = QByteArray(100 << 20, '\0');
        const QByteArray bytes = deflatedFile(ctDataset(spec));
        spec.privateBlob.clear();
        QVERIFY(bytes.size() < 1000000);
        const std::string reason = skipReason(bytes, *this);
        QVERIFY2(contains(reason, "inflates to more than 64 MiB"), reason.c_str());
    }

    // A corrupt deflate stream is named as such, not parsed.
    void aCorruptDeflateStreamIsRefused() {
        QByteArray bytes = deflatedFile(ctDataset(ImageSpec{}));
        const qsizetype dataset = DicomBytes::fileStart("1.2.840.10008.5.1.4.1.1.2", DeflatedTransferSyntax).bytes().size();
        bytes[dataset] = char(0xFF); // block type 3: reserved, an error
        const std::string reason = skipReason(bytes, *this);
        QVERIFY2(contains(reason, "deflate"), reason.c_str());
    }

    // A FIFO named as the DICOM file hung in open(); it is refused at once
    // by every door (the scan, the header read, the loader).
    void aFifoAsTheDicomPathIsRefusedAtOnce() {
        const QString path = m_dir.filePath("fifo.dcm");
        QCOMPARE(::mkfifo(QFile::encodeName(path).constData(), 0600), 0);
        QElapsedTimer timer;
        timer.start();
        QVERIFY(contains(readDicomHeader(path.toStdString()).skipReason, "not a regular file"));
        QVERIFY(!parseHeaderPrefix(path.toStdString()));
        const std::string error = loadError(path);
        QVERIFY2(contains(error, "not a file or a folder"), error.c_str());
        QVERIFY2(timer.elapsed() < 1000, qPrintable(QString("%1 ms").arg(timer.elapsed())));
    }

    // The fast header read stops at the pixel data; whatever follows it is
    // left to the whole-file checks, so nesting there is still refused.
    void deepNestingAfterThePixelDataFailsCleanly() {
        DicomBytes tail;
        for (int i = 0; i < 1000; ++i) {
            tail.header(0xFFFC, 0xFFFC, "SQ", 0xFFFFFFFF);
            tail.raw(QByteArray("\xFE\xFF\x00\xE0\xFF\xFF\xFF\xFF", 8));
        }
        const QString path = save(ctImage(ImageSpec{}) + tail.bytes());
        QVERIFY(!parseHeaderPrefix(path.toStdString()));
        QCOMPARE(readDicomHeader(path.toStdString()).skipReason, std::string("sequences nested deeper than 32 levels"));
    }

    // A long private value before the pixel data: the header read grows past
    // it (DCMTK leaves it on disk), and the pixels are still read directly.
    void longPrivateValueBeforeThePixelData() {
        ImageSpec spec;
        spec.privateBlob = QByteArray(100000, '\x5A');
        spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
        const QString path = save(ctImage(spec));
        QVERIFY(parseHeaderPrefix(path.toStdString()).has_value()); // the fast read, not the whole file
        QVERIFY(readDicomHeader(path.toStdString()).header.pixelDataOffset > 100000);
        QCOMPARE(openDicom(path.toStdString()).volume.at(3, 3, 0), int16_t(15));
        // Declared longer than the file: refused as before, not allocated.
        QByteArray bytes = ctImage(spec);
        const qsizetype blob = bytes.indexOf(QByteArray("\x29\x00\x10\x10OB", 6));
        QVERIFY(blob > 0);
        bytes[blob + 8] = char(0xF0);
        bytes[blob + 11] = char(0x7F);
        const std::string error = loadError(save(bytes));
        QVERIFY2(contains(error, "truncated") || contains(error, "damaged"), error.c_str());
    }

    // A record whose file ID has a component longer than a file name may be
    // (the file system's ENAMETOOLONG) is skipped with its reason; the
    // other records still load.
    void overlongDicomDirComponentSkipsOnlyThatRecord() {
        const QString dir = folder();
        save(ctImage(ImageSpec{}), QString("d%1/IMG1").arg(m_count));
        const std::string longName(300, 'A');
        const DicomScan scan = scanDicom(writeDicomDir(dir, {longName, "IMG1", "SUB\\" + longName}).toStdString());
        QCOMPARE(scan.series.size(), size_t(1));
        QCOMPARE(scan.skipped.size(), size_t(2));
        for (const SkippedFile& s : scan.skipped)
            QVERIFY2(contains(s.reason, "DICOMDIR"), s.reason.c_str());
    }

    // Sequences nested by their defined lengths alone (no delimiters): DCMTK
    // recurses as deep as for undefined lengths, so they are counted too.
    void deepDefinedLengthNestingFailsCleanly() {
        constexpr int Depth = 20000;
        constexpr uint32_t Level = 12 + 8; // an SQ header (explicit VR) and an item header
        DicomBytes b = DicomBytes::fileStart();
        b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        QByteArray nested;
        nested.reserve(Depth * int(Level));
        for (int d = 0; d < Depth; ++d) {
            const uint32_t inner = Level * uint32_t(Depth - d - 1);
            DicomBytes level;
            level.header(0x0008, 0x1115, "SQ", 8 + inner);
            QByteArray item("\xFE\xFF\x00\xE0", 4);
            for (int i = 0; i < 4; ++i)
                item.append(char((inner >> (8 * i)) & 0xff));
            nested.append(level.bytes()).append(item);
        }
        b.raw(nested);
        const QString path = save(b.bytes());
        QCOMPARE(readDicomHeader(path.toStdString()).skipReason, std::string("sequences nested deeper than 32 levels"));
        QVERIFY(contains(loadError(path), "nested deeper"));
    }

    // Defined-length items side by side (a functional-groups sequence, say)
    // are not nesting: a multi-frame object with one item per frame loads.
    void manyDefinedLengthItemsAtOneLevelLoad() {
        const QString dir = folder();
        DicomWriteOptions options;
        options.multiFrame = true;
        writeDicomSeries(smallPhantom(40), dir.toStdString(), options);
        QCOMPARE(openDicom(dir.toStdString()).volume.dims().z, int64_t(40));
    }

    // A trailing element whose value ends with bytes shaped like a PixelData
    // header of the right length: the pixels shown are the file's pixel
    // data, never those bytes.
    void fakePixelDataHeaderInATrailingElementIsNotTrusted() {
        ImageSpec spec;
        spec.pixels = words16({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
        DicomBytes fake;
        fake.header(0x7FE0, 0x0010, "OW", uint32_t(spec.pixels.size()));
        fake.raw(QByteArray(spec.pixels.size(), '\x77'));
        DicomBytes tail;
        tail.element(0xFFFC, 0xFFFC, "OB", QByteArray(2, '\0') + fake.bytes());
        const QString path = save(ctImage(spec) + tail.bytes());
        QCOMPARE(readDicomHeader(path.toStdString()).header.pixelDataOffset, int64_t(-1));
        const DicomVolume v = openDicom(path.toStdString());
        QCOMPARE(v.volume.at(3, 3, 0), int16_t(15));
        QCOMPARE(v.volume.at(1, 0, 0), int16_t(1));
    }

    // Finite positions far out, and positions whose projection on the
    // normal overflows: refused by name, never a slice count from inf.
    void overflowingPositionsAreRefused() {
        ImageSpec far;
        far.position = "0\\-1.7e308\\1.7e308";
        far.orientation = "1\\0\\0\\0\\0.70710678\\0.70710678";
        QVERIFY(contains(skipReason(ctImage(far), *this), "ImagePositionPatient"));
        StackInput input{{{0, -1.7e308, 1.7e308}, {0, 1.7e308, -1.7e308}},
                         {1, 0, 0}, normalized(Vec3{0, 1, 1}), 0.5, 0.5, 1.0, 4, 4};
        QVERIFY_THROWS_EXCEPTION(InputError, computeStackGeometry(input));
    }

    // A rescale that maps stored values beyond any real data (and towards
    // inf) is refused, not turned into an infinite value map.
    void hugeRescaleSlopeIsRefused() {
        ImageSpec spec;
        spec.slope = "1e300";
        const std::string error = loadError(save(ctImage(spec)));
        QVERIFY2(contains(error, "beyond"), error.c_str());
    }

    // An Enhanced object whose frames each carry their own rescale: the
    // value tables stay per thread, not one per frame (2.8 GiB before).
    void perFrameRescalesShareBoundedTables() {
        const QString dir = folder();
        const Volume mr = mrPhantom(64, 0.5, -100.0);
        DicomWriteOptions options;
        options.modality = DicomModality::MR;
        options.storage = DicomPixelStorage::Unsigned16;
        options.multiFrame = true;
        options.perFrameRescale = true;
        options.rescaleSlope = 0.5;
        options.rescaleIntercept = -100.0;
        writeDicomSeries(mr, dir.toStdString(), options);
        DicomScan scan = scanDicom(dir.toStdString());
        QCOMPARE(scan.series.size(), size_t(1));
        DicomSeries series = scan.series[0];
        // Every frame its own intercept, as in the crafted file.
        std::vector<DicomFrame>& frames = series.files[0].frames;
        for (size_t k = 0; k < frames.size(); ++k)
            frames[k].intercept += double(k) * 0.5;
        resetPeakRss();
        const int64_t before = peakRss();
        const DicomVolume loaded = loadDicomSeries(series);
        const int64_t grown = peakRss() - before;
        // 64 tables of 704 KiB would be 44 MiB; per thread, a table and a
        // frame buffer (plus the volume and the file DCMTK holds).
        const int64_t bound = int64_t(idealRenderThreads()) * (int64_t(1) << 20) + (int64_t(12) << 20);
        QVERIFY2(grown < bound, qPrintable(QString("peak RSS grew by %1 MiB").arg(grown >> 20)));
        // Frame k went up by k/2: within the quantisation step of the map.
        const ValueMap& map = loaded.volume.valueMap;
        for (int64_t k : {0, 10, 63}) {
            const double want = mr.valueMap.toValue(mr.at(20, 30, k)) + 0.5 * double(k);
            const double got = map.toValue(loaded.volume.at(20, 30, k));
            QVERIFY2(std::abs(got - want) <= map.scale, qPrintable(QString("slice %1: %2 vs %3").arg(k).arg(got).arg(want)));
        }
    }

    // Every buffer of a load is planned before the first is made: with a
    // memory limit below the voxels plus the tables, the load is refused
    // naming the sum and its parts.
    void theLoadersMemoryPlanComesFirst() {
        const QString dir = folder();
        writeDicomSeries(smallPhantom(8), dir.toStdString());
        setMemoryLimitBytes(int64_t(600) << 10); // the voxels (64 KiB) fit; with the tables (704 KiB) not
        const std::string error = loadError(dir);
        setMemoryLimitBytes(0);
        QVERIFY2(contains(error, "needs") && contains(error, "value tables") && contains(error, "voxels"),
                 error.c_str());
        QVERIFY(loadError(dir).empty());
    }

    void cancellationStopsLoading() {
        const QString dir = folder();
        writeDicomSeries(smallPhantom(8), dir.toStdString());
        std::atomic<bool> cancel{false};
        int64_t calls = 0;
        std::mutex mutex;
        const DicomScan scan = scanDicom(dir.toStdString());
        auto progress = [&](int64_t, int64_t) {
            std::lock_guard lock(mutex);
            ++calls;
            cancel = true;
        };
        QVERIFY_THROWS_EXCEPTION(InputError, loadDicomSeries(scan.series[0], progress, &cancel));
        QVERIFY(calls >= 1 && calls < 8 + 2);
    }
};

QTEST_GUILESS_MAIN(TestDicomBadInput)
#include "tst_dicombadinput.moc"
