// The phantom written as DICOM in every supported transfer syntax loads back
// voxel for voxel with the right geometry, and agrees with ITK's reader.
#include "DicomLoader.h"
#include "DicomPrefix.h"
#include "DicomTestUtil.h"
#include "DicomWriter.h"

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageSeriesReader.h>

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QTemporaryDir>

using namespace fovea;
using namespace fovea::test;

Q_DECLARE_METATYPE(fovea::DicomTransferSyntax)

class TestDicomRoundTrip : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    int m_folders = 0;

    QString newFolder() { return m_dir.filePath(QString("series%1").arg(++m_folders)); }

    static void checkGeometry(const Volume& loaded, const Volume& written) {
        QCOMPARE(loaded.dims(), written.dims());
        QVERIFY(near(loaded.spacing, written.spacing, 1e-6));
        QVERIFY(near(loaded.origin, written.origin, 1e-6));
        QVERIFY(nearMatrix(loaded.direction, written.direction, 1e-9));
    }

    // Uncompressed little-endian files take the fast header read (headers
    // only, pixels read directly); the rest are parsed whole by DCMTK.
    static void checkHeaderRead(const std::string& file, DicomTransferSyntax syntax) {
        const bool fast = syntax == DicomTransferSyntax::ExplicitLittle || syntax == DicomTransferSyntax::ImplicitLittle;
        QCOMPARE(parseHeaderPrefix(file).has_value(), fast);
        QCOMPARE(readDicomHeader(file).header.pixelDataOffset >= 0, fast);
    }

    static void addSyntaxRows() {
        QTest::addColumn<DicomTransferSyntax>("syntax");
        for (DicomTransferSyntax s : AllDicomTransferSyntaxes)
            QTest::newRow(transferSyntaxName(s).c_str()) << s;
    }

  private slots:
    void everySyntaxRoundTrips_data() { addSyntaxRows(); }
    void everySyntaxRoundTrips() {
        QFETCH(DicomTransferSyntax, syntax);
        const Volume phantom = smallPhantom();
        const QString folder = newFolder();
        DicomWriteOptions options;
        options.syntax = syntax;
        options.shuffleFileNames = true; // order must come from positions, not names
        const auto files = writeDicomSeries(phantom, folder.toStdString(), options);
        QCOMPARE(files.size(), size_t(64));
        QCOMPARE(readDicomHeader(files.front()).header.transferSyntaxUid, transferSyntaxUid(syntax));
        checkHeaderRead(files.front(), syntax);
        const DicomVolume loaded = openDicom(folder.toStdString());
        checkGeometry(loaded.volume, phantom);
        QCOMPARE(loaded.volume.valueMap, (ValueMap{1.0, 0.0})); // CT in HU is stored exactly
        QCOMPARE(mappedDifferences(loaded.volume, phantom), int64_t(0));
        QVERIFY2(loaded.warnings.empty(), loaded.warnings.empty() ? "" : loaded.warnings.front().c_str());
    }

    void enhancedMultiFrameRoundTrips_data() { addSyntaxRows(); }
    void enhancedMultiFrameRoundTrips() {
        QFETCH(DicomTransferSyntax, syntax);
        const Volume phantom = smallPhantom(16);
        const QString folder = newFolder();
        DicomWriteOptions options;
        options.syntax = syntax;
        options.multiFrame = true;
        const auto files = writeDicomSeries(phantom, folder.toStdString(), options);
        QCOMPARE(files.size(), size_t(1));
        QCOMPARE(readDicomHeader(files.front()).header.transferSyntaxUid, transferSyntaxUid(syntax));
        checkHeaderRead(files.front(), syntax);
        const DicomVolume loaded = openDicom(files.front()); // the file itself
        checkGeometry(loaded.volume, phantom);
        QCOMPARE(mappedDifferences(loaded.volume, phantom), int64_t(0));
    }

    // Unsigned 12-bit words with junk in the top bits and an intercept:
    // masking and rescale must give the same HU.
    void maskedUnsignedRoundTrips_data() { addSyntaxRows(); }
    void maskedUnsignedRoundTrips() {
        QFETCH(DicomTransferSyntax, syntax);
        const Volume phantom = smallPhantom(8);
        const QString folder = newFolder();
        DicomWriteOptions options;
        options.syntax = syntax;
        options.storage = DicomPixelStorage::Unsigned12Masked;
        writeDicomSeries(phantom, folder.toStdString(), options);
        const DicomVolume loaded = openDicom(folder.toStdString());
        QCOMPARE(loaded.volume.valueMap, (ValueMap{1.0, 0.0}));
        QCOMPARE(mappedDifferences(loaded.volume, phantom), int64_t(0));
    }

    void obliqueOrientationRoundTrips() {
        Volume phantom = smallPhantom(8);
        const double c = std::cos(0.3), s = std::sin(0.3);
        phantom.direction = Mat3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
        phantom.origin = {12.5, -40.25, 100.0};
        phantom.spacing = {0.7, 0.8, 2.5};
        const QString folder = newFolder();
        writeDicomSeries(phantom, folder.toStdString());
        const DicomVolume loaded = openDicom(folder.toStdString());
        checkGeometry(loaded.volume, phantom);
        QCOMPARE(mappedDifferences(loaded.volume, phantom), int64_t(0));
    }

    void geometryAgreesWithItk() {
        Volume phantom = smallPhantom(12);
        phantom.origin = {-10.0, 20.0, -30.0};
        phantom.spacing = {0.6, 0.6, 1.25};
        const QString folder = newFolder();
        DicomWriteOptions options;
        options.shuffleFileNames = true;
        writeDicomSeries(phantom, folder.toStdString(), options);
        const DicomVolume ours = openDicom(folder.toStdString());

        auto names = itk::GDCMSeriesFileNames::New();
        names->SetUseSeriesDetails(false);
        names->SetDirectory(folder.toStdString());
        const auto uids = names->GetSeriesUIDs();
        QCOMPARE(uids.size(), size_t(1));
        using Image = itk::Image<short, 3>;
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
        const short* itkVoxels = itkImage->GetBufferPointer();
        QVERIFY(std::equal(itkVoxels, itkVoxels + ours.volume.voxelCount(), ours.volume.data()));
    }

    // Beyond the memory budget a series is decoded into the volume cache
    // once; the next open maps it, the same voxels and warnings; a file
    // rewritten or removed makes another key, so it is decoded again.
    void aSeriesBeyondTheBudgetIsCachedThenReused() {
        struct PolicyReset {
            ~PolicyReset() { setVoxelStoragePolicy({}); }
        } reset;
        const QString cache = newFolder();
        QDir().mkpath(cache);
        setVoxelStoragePolicy({int64_t(64) << 10, m_dir.path().toStdString(), cache.toStdString()});
        const Volume phantom = smallPhantom();
        const QString folder = newFolder();
        const auto files = writeDicomSeries(phantom, folder.toStdString());
        const DicomVolume built = openDicom(folder.toStdString());
        QCOMPARE(built.cache, CacheUse::Built);
        QVERIFY(built.volume.onDisk());
        QCOMPARE(mappedDifferences(built.volume, phantom), int64_t(0));
        const DicomVolume reused = openDicom(folder.toStdString());
        QCOMPARE(reused.cache, CacheUse::Reused);
        checkGeometry(reused.volume, phantom);
        QCOMPARE(reused.volume.valueMap, built.volume.valueMap);
        QCOMPARE(reused.warnings, built.warnings);
        QCOMPARE(mappedDifferences(reused.volume, phantom), int64_t(0));
        QFile touched(QString::fromStdString(files[10]));
        QVERIFY(touched.open(QIODevice::ReadWrite));
        QVERIFY(touched.setFileTime(QDateTime::currentDateTime().addSecs(-60), QFileDevice::FileModificationTime));
        touched.close();
        QCOMPARE(openDicom(folder.toStdString()).cache, CacheUse::Built);
        QCOMPARE(openDicom(folder.toStdString()).cache, CacheUse::Reused);
        QVERIFY(QFile::remove(QString::fromStdString(files.back())));
        QCOMPARE(openDicom(folder.toStdString()).cache, CacheUse::Built);
    }
};

QTEST_GUILESS_MAIN(TestDicomRoundTrip)
#include "tst_dicomroundtrip.moc"
