// MR as scanners write it: unsigned 16-bit words (here above 32767), as a
// classic MR Image Storage series and as one Enhanced MR Image Storage object
// with per-frame functional groups. Both load back voxel for voxel through
// the range-preserving value map, with the right geometry, and the classic
// series agrees with ITK's reader.
#include "DicomLoader.h"
#include "DicomPrefix.h"
#include "DicomTestUtil.h"
#include "DicomWriter.h"

#include <dcmtk/dcmdata/dcuid.h>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageSeriesReader.h>

#include <QTemporaryDir>

using namespace fovea;
using namespace fovea::test;

Q_DECLARE_METATYPE(fovea::DicomTransferSyntax)

class TestDicomMr : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    int m_folders = 0;

    std::string newFolder() { return m_dir.filePath(QString("mr%1").arg(++m_folders)).toStdString(); }

    static DicomWriteOptions mrOptions(DicomTransferSyntax syntax = DicomTransferSyntax::ExplicitLittle) {
        DicomWriteOptions o;
        o.modality = DicomModality::MR;
        o.storage = DicomPixelStorage::Unsigned16;
        o.syntax = syntax;
        o.description = "Fovea MR phantom";
        return o;
    }

    static void addSyntaxRows() {
        QTest::addColumn<DicomTransferSyntax>("syntax");
        for (DicomTransferSyntax s : AllDicomTransferSyntaxes)
            QTest::newRow(transferSyntaxName(s).c_str()) << s;
    }

    // Voxels, value statistics and geometry as written; MR is no CT in HU,
    // so no identity map, and values above 32767 must not be clipped.
    static void checkLoaded(const DicomVolume& loaded, const Volume& written) {
        QCOMPARE(loaded.volume.dims(), written.dims());
        QVERIFY(near(loaded.volume.spacing, written.spacing, 1e-6));
        QVERIFY(near(loaded.volume.origin, written.origin, 1e-6));
        QVERIFY(nearMatrix(loaded.volume.direction, written.direction, 1e-9));
        QCOMPARE(mappedDifferences(loaded.volume, written), int64_t(0));
        const ValueStats want = mappedStats(written), got = mappedStats(loaded.volume);
        QCOMPARE(got.min, want.min);
        QCOMPARE(got.max, want.max);
        QVERIFY(std::abs(got.mean - want.mean) <= 1e-9 * std::max(1.0, std::abs(want.mean)));
        QVERIFY2(loaded.warnings.empty(), loaded.warnings.empty() ? "" : loaded.warnings.front().c_str());
    }

    static const DicomSeries& onlySeries(const DicomScan& scan) {
        if (scan.series.size() != 1)
            qFatal("expected one series, found %zu", scan.series.size());
        return scan.series.front();
    }

  private slots:
    void phantomHasWordsAbove32767() {
        const Volume mr = mrPhantom();
        QVERIFY(mappedStats(mr).max > 50000);
        QCOMPARE(mappedStats(mr).min, 0.0);
    }

    void classicSeriesRoundTrips_data() { addSyntaxRows(); }
    void classicSeriesRoundTrips() {
        QFETCH(DicomTransferSyntax, syntax);
        const Volume mr = mrPhantom();
        const std::string folder = newFolder();
        DicomWriteOptions options = mrOptions(syntax);
        options.shuffleFileNames = true;
        const auto files = writeDicomSeries(mr, folder, options);
        QCOMPARE(files.size(), size_t(16));
        const DicomHeaderResult header = readDicomHeader(files.front());
        QCOMPARE(header.header.sopClassUid, std::string(UID_MRImageStorage));
        QCOMPARE(header.header.modality, std::string("MR"));
        QVERIFY(!header.header.layout.isSigned);
        const DicomScan scan = scanDicom(folder);
        QCOMPARE(onlySeries(scan).modality, std::string("MR"));
        checkLoaded(loadDicomSeries(onlySeries(scan)), mr);
    }

    void enhancedObjectRoundTrips_data() { addSyntaxRows(); }
    void enhancedObjectRoundTrips() {
        QFETCH(DicomTransferSyntax, syntax);
        const Volume mr = mrPhantom();
        const std::string folder = newFolder();
        DicomWriteOptions options = mrOptions(syntax);
        options.multiFrame = true;
        const auto files = writeDicomSeries(mr, folder, options);
        QCOMPARE(files.size(), size_t(1));
        const DicomHeaderResult header = readDicomHeader(files.front());
        QCOMPARE(header.header.sopClassUid, std::string(UID_EnhancedMRImageStorage));
        QCOMPARE(header.header.frames.size(), size_t(16));
        const DicomScan scan = scanDicom(files.front());
        QCOMPARE(onlySeries(scan).modality, std::string("MR"));
        checkLoaded(loadDicomSeries(onlySeries(scan)), mr);
    }

    // Per-frame Pixel Value Transformation with a fractional slope (as Philips
    // writes it): kept exactly under slope x (stored words, shifted).
    void enhancedPerFrameFractionalRescale() {
        const Volume mr = mrPhantom(16, 0.5, -100.0);
        DicomWriteOptions options = mrOptions();
        options.multiFrame = true;
        options.perFrameRescale = true;
        options.rescaleSlope = 0.5;
        options.rescaleIntercept = -100.0;
        const auto files = writeDicomSeries(mr, newFolder(), options);
        const DicomHeaderResult header = readDicomHeader(files.front());
        QCOMPARE(header.header.frames.back().slope, 0.5);
        QCOMPARE(header.header.frames.back().intercept, -100.0);
        const DicomVolume loaded = openDicom(files.front());
        checkLoaded(loaded, mr);
        QCOMPARE(loaded.volume.valueMap.scale, 0.5);
    }

    // Classic MR with a rescale present (written only when not the identity).
    void classicSeriesWithRescale() {
        const Volume mr = mrPhantom(8, 2.0, 10.0);
        DicomWriteOptions options = mrOptions();
        options.rescaleSlope = 2.0;
        options.rescaleIntercept = 10.0;
        const std::string folder = newFolder();
        writeDicomSeries(mr, folder, options);
        checkLoaded(openDicom(folder), mr);
    }

    // Oblique MR planes (as in a tilted sagittal stack): geometry from the
    // shared Plane Orientation and per-frame Plane Position.
    void enhancedObliqueGeometry() {
        Volume mr = mrPhantom(8);
        const double c = std::cos(0.4), s = std::sin(0.4);
        mr.direction = Mat3{{{0, s, c}, {1, 0, 0}, {0, c, -s}}};
        mr.origin = {-80.5, 20.25, 33.0};
        mr.spacing = {0.9, 0.8, 3.0};
        DicomWriteOptions options = mrOptions();
        options.multiFrame = true;
        checkLoaded(openDicom(writeDicomSeries(mr, newFolder(), options).front()), mr);
    }

    // A header larger than the loader's first read (many per-frame items)
    // still has its pixel data read directly, without a second parse.
    void longEnhancedHeaderIsReadDirectly() {
        Volume mr(Dims{8, 8, 300});
        for (int64_t i = 0; i < mr.voxelCount(); ++i)
            mr.data()[i] = int16_t(i % 65536 - 32768);
        mr.valueMap = {1.0, 32768.0};
        DicomWriteOptions options = mrOptions();
        options.multiFrame = true;
        options.perFrameRescale = true;
        const auto files = writeDicomSeries(mr, newFolder(), options);
        const DicomHeaderResult header = readDicomHeader(files.front());
        QCOMPARE(header.kind, DicomFileKind::Image);
        QVERIFY(parseHeaderPrefix(files.front()).has_value());
        QVERIFY(header.header.pixelDataOffset > 16 * 1024);
        checkLoaded(openDicom(files.front()), mr);
    }

    void classicSeriesAgreesWithItk() {
        Volume mr = mrPhantom(12);
        mr.origin = {-10.0, 20.0, -30.0};
        mr.spacing = {0.6, 0.6, 1.25};
        const std::string folder = newFolder();
        DicomWriteOptions options = mrOptions();
        options.shuffleFileNames = true;
        writeDicomSeries(mr, folder, options);
        const DicomVolume ours = openDicom(folder);

        auto names = itk::GDCMSeriesFileNames::New();
        names->SetUseSeriesDetails(false);
        names->SetDirectory(folder);
        const auto uids = names->GetSeriesUIDs();
        QCOMPARE(uids.size(), size_t(1));
        using Image = itk::Image<unsigned short, 3>; // MR words, unclipped
        auto reader = itk::ImageSeriesReader<Image>::New();
        reader->SetImageIO(itk::GDCMImageIO::New());
        reader->SetFileNames(names->GetFileNames(uids.front()));
        reader->Update();
        const Image* itkImage = reader->GetOutput();
        const auto size = itkImage->GetLargestPossibleRegion().GetSize();
        QCOMPARE((Dims{int64_t(size[0]), int64_t(size[1]), int64_t(size[2])}), ours.volume.dims());
        for (unsigned a = 0; a < 3; ++a) {
            QVERIFY(std::abs(itkImage->GetSpacing()[a] - ours.volume.spacing[int(a)]) < 1e-4);
            QVERIFY(std::abs(itkImage->GetOrigin()[a] - ours.volume.origin[int(a)]) < 1e-4);
            for (unsigned b = 0; b < 3; ++b)
                QVERIFY(std::abs(itkImage->GetDirection()[a][b] - ours.volume.direction.m[a][b]) < 1e-6);
        }
        const unsigned short* itkVoxels = itkImage->GetBufferPointer();
        int64_t differ = 0;
        for (int64_t i = 0; i < ours.volume.voxelCount(); ++i)
            differ += double(itkVoxels[i]) != ours.volume.valueMap.toValue(ours.volume.data()[i]) ? 1 : 0;
        QCOMPARE(differ, int64_t(0));
    }
};

QTEST_GUILESS_MAIN(TestDicomMr)
#include "tst_dicommr.moc"
