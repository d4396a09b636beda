// A rendering as DICOM Secondary Capture: the source's patient and study
// copied, a new series, the pixels exact, read back with DCMTK; a source
// that is no DICOM image and a path that cannot be written are plain
// errors with nothing left behind; the loader still opens the series the
// capture joined.
#include "CpuSceneRenderer.h"
#include "DicomLoader.h"
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "ImageCheck.h"
#include "Keyframes.h"
#include "SecondaryCapture.h"
#include "StudyTestData.h"
#include "VolumeLoader.h"

#include <QDir>
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <vector>

using namespace fovea;

namespace {

std::string stringOf(DcmItem& ds, const DcmTagKey& key) {
    OFString value;
    ds.findAndGetOFStringArray(key, value);
    return value.c_str();
}

// An odd width: DICOM's rows are tight, QImage's would be padded.
std::vector<uint8_t> pattern(int w, int h) {
    std::vector<uint8_t> rgb(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = uint8_t((i * 7919) >> 3);
    return rgb;
}

} // namespace

class TestSecondaryCapture : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    std::vector<std::string> writeSource(const QString& name) {
        return writeDicomSeries(test::smallPhantom(8),
                                QDir(m_dir.path()).filePath(name).toStdString(),
                                test::doeCtOptions());
    }

  private slots:
    void joinsTheSourceStudyWithExactPixels() {
        const std::vector<std::string> source = writeSource("series");
        const int w = 37, h = 23;
        const std::vector<uint8_t> rgb = pattern(w, h);
        SecondaryCapture capture;
        capture.sourceFile = source.front();
        capture.derivation = "Fovea volume rendering: hybrid, composite";
        const std::string path = QDir(m_dir.path()).filePath("series/render.dcm").toStdString();
        const std::string uid = writeSecondaryCapture(capture, rgb.data(), w, h, path);

        DcmFileFormat sourceFile, file;
        QVERIFY(sourceFile.loadFile(source.front().c_str()).good());
        QVERIFY(file.loadFile(path.c_str()).good());
        DcmDataset& ds = *file.getDataset();
        DcmDataset& src = *sourceFile.getDataset();
        QCOMPARE(stringOf(ds, DCM_SOPClassUID), std::string(UID_SecondaryCaptureImageStorage));
        QCOMPARE(stringOf(ds, DCM_SOPInstanceUID), uid);
        QCOMPARE(stringOf(*file.getMetaInfo(), DCM_MediaStorageSOPClassUID),
                 std::string(UID_SecondaryCaptureImageStorage));
        for (const DcmTagKey& key : {DCM_PatientName, DCM_PatientID, DCM_PatientBirthDate,
                                     DCM_StudyInstanceUID, DCM_StudyDate, DCM_StudyDescription})
            QCOMPARE(stringOf(ds, key), stringOf(src, key));
        QCOMPARE(stringOf(ds, DCM_PatientName), std::string("Doe^Jane"));
        QVERIFY(stringOf(ds, DCM_SeriesInstanceUID) != stringOf(src, DCM_SeriesInstanceUID));
        QVERIFY(!stringOf(ds, DCM_SeriesInstanceUID).empty());
        QCOMPARE(stringOf(ds, DCM_Modality), std::string("OT"));
        QCOMPARE(stringOf(ds, DCM_ConversionType), std::string("WSD"));
        QCOMPARE(stringOf(ds, DCM_ImageType), std::string("DERIVED\\SECONDARY"));
        QCOMPARE(stringOf(ds, DCM_BurnedInAnnotation), std::string("NO"));
        QCOMPARE(stringOf(ds, DCM_DerivationDescription), capture.derivation);
        QCOMPARE(stringOf(ds, DCM_PhotometricInterpretation), std::string("RGB"));
        Uint16 rows = 0, columns = 0, samples = 0, bits = 0;
        ds.findAndGetUint16(DCM_Rows, rows);
        ds.findAndGetUint16(DCM_Columns, columns);
        ds.findAndGetUint16(DCM_SamplesPerPixel, samples);
        ds.findAndGetUint16(DCM_BitsAllocated, bits);
        QCOMPARE(int(rows), h);
        QCOMPARE(int(columns), w);
        QCOMPARE(int(samples), 3);
        QCOMPARE(int(bits), 8);
        const Uint8* pixels = nullptr;
        unsigned long count = 0;
        QVERIFY(ds.findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
        QCOMPARE(count, static_cast<unsigned long>((rgb.size() + 1) &
                                                   ~size_t(1))); // DICOM pads to an even length
        QVERIFY(std::equal(rgb.begin(), rgb.end(), pixels));
        // The series folder still opens as the CT it was, the capture beside it.
        const DicomVolume volume = openDicom(QDir(m_dir.path()).filePath("series").toStdString());
        QCOMPARE(volume.volume.dims().z, int64_t(8));
        QCOMPARE(volume.seriesUid, stringOf(src, DCM_SeriesInstanceUID));
    }

    // `fovea render --out FRAME.dcm`: the frame as a capture of the scene's
    // series; a scene of a phantom is exit 2, said before any rendering.
    void theRenderCommandWritesACapture() {
        const std::vector<std::string> source = writeSource("cli");
        const QDir dir(m_dir.path());
        const QString scene = test::writeFile(
            dir, "cli.json",
            QStringLiteral(R"({"volume": "%1", "mode": "cpu", "viewport": [64, 48]})")
                .arg(dir.filePath("cli"))
                .toUtf8());
        const QString out = dir.filePath("cli-frame.dcm");
        const test::ProcessRun run = test::runFovea({"render", scene, "--out", out}, false, 120000);
        QVERIFY2(run.code == 0, run.err.constData());
        DcmFileFormat file;
        QVERIFY(file.loadFile(out.toLocal8Bit().constData()).good());
        QCOMPARE(stringOf(*file.getDataset(), DCM_SOPClassUID),
                 std::string(UID_SecondaryCaptureImageStorage));
        QCOMPARE(stringOf(*file.getDataset(), DCM_PatientName), std::string("Doe^Jane"));
        QVERIFY(QString::fromStdString(stringOf(*file.getDataset(), DCM_DerivationDescription))
                    .startsWith("Fovea volume rendering"));
        const QString phantom =
            test::writeFile(dir, "phantom.json", R"({"volume": "phantom:tiny", "mode": "cpu"})");
        const test::ProcessRun refused = test::runFovea(
            {"render", phantom, "--out", dir.filePath("phantom.dcm")}, false, 120000);
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("phantom:tiny is not a DICOM series"),
                 refused.err.constData());
        QVERIFY(!QFile::exists(dir.filePath("phantom.dcm")));
    }

    // `fovea movie --orbit N`: N frames in an H.264 MP4 (counted by ffprobe)
    // or in one Multi-frame True Color Secondary Capture, whose first frame
    // is `fovea render`'s frame of the same scene, byte for byte.
    void theMovieCommandWritesAnOrbit() {
        writeSource("movie");
        const QDir dir(m_dir.path());
        const QString scene = test::writeFile(
            dir, "movie.json",
            QStringLiteral(R"({"volume": "%1", "mode": "cpu", "viewport": [45, 31]})")
                .arg(dir.filePath("movie"))
                .toUtf8());
        const QString mp4 = dir.filePath("orbit.mp4");
        const test::ProcessRun made =
            test::runFovea({"movie", scene, "--orbit", "36", "--out", mp4}, false, 120000);
        QVERIFY2(made.code == 0, made.err.constData());
        QProcess probe;
        probe.start("ffprobe",
                    {"-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                     "stream=nb_read_frames,codec_name", "-of", "csv=p=0", mp4});
        QVERIFY(probe.waitForFinished(60000));
        QCOMPARE(QString::fromLatin1(probe.readAllStandardOutput()).trimmed(), QString("h264,36"));
        // Each decoded frame is within 40 dB of `fovea render`'s frame for that frame's camera.
        QProcess decode;
        decode.start("ffmpeg", {"-v", "error", "-i", mp4, "-vf", "crop=45:31:0:0",
                                dir.filePath("decoded-%d.png")});
        QVERIFY(decode.waitForFinished(60000) && decode.exitCode() == 0);
        const Scene base = Scene::load(scene);
        const LoadedVolume loaded = loadVolume(dir.filePath("movie"));
        double worst = 1e9;
        for (int i = 0; i < 36; ++i) {
            Scene turned = base;
            turned.camera = sceneCamera(base, *loaded.volume);
            azimuth(*turned.camera, 360.0 * i / 36);
            const QString turnedScene = dir.filePath(QString("turned-%1.json").arg(i));
            turned.save(turnedScene);
            const QString still = dir.filePath(QString("turned-%1.png").arg(i));
            QCOMPARE(test::runFovea({"render", turnedScene, "--out", still}, false, 120000).code,
                     0);
            const QImage decoded(dir.filePath(QString("decoded-%1.png").arg(i + 1)));
            const double db = test::psnr(decoded, QImage(still));
            worst = std::min(worst, db);
            QVERIFY2(db >= 40.0, qPrintable(QString("frame %1: %2 dB").arg(i).arg(db)));
        }
        qInfo("36 movie frames against fovea render: worst %.1f dB", worst);

        const QString dcm = dir.filePath("orbit.dcm");
        const test::ProcessRun captured =
            test::runFovea({"movie", scene, "--orbit", "4", "--out", dcm}, false, 120000);
        QVERIFY2(captured.code == 0, captured.err.constData());
        DcmFileFormat file;
        QVERIFY(file.loadFile(dcm.toLocal8Bit().constData()).good());
        DcmDataset& ds = *file.getDataset();
        QCOMPARE(stringOf(ds, DCM_SOPClassUID),
                 std::string(UID_MultiframeTrueColorSecondaryCaptureImageStorage));
        QCOMPARE(stringOf(ds, DCM_NumberOfFrames), std::string("4"));
        QCOMPARE(stringOf(ds, DCM_PatientName), std::string("Doe^Jane"));
        const Uint8* pixels = nullptr;
        unsigned long count = 0;
        QVERIFY(ds.findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
        QCOMPARE(count, static_cast<unsigned long>((4 * 45 * 31 * 3 + 1) & ~1));
        const QString png = dir.filePath("still.png");
        QCOMPARE(test::runFovea({"render", scene, "--out", png}, false, 120000).code, 0);
        const QImage still = QImage(png).convertToFormat(QImage::Format_RGB888);
        for (int y = 0; y < 31; ++y)
            QVERIFY(
                std::equal(pixels + y * 45 * 3, pixels + (y + 1) * 45 * 3, still.constScanLine(y)));

        const QString phantom =
            test::writeFile(dir, "orbit-phantom.json", R"({"volume": "phantom:tiny"})");
        const test::ProcessRun refused = test::runFovea(
            {"movie", phantom, "--orbit", "4", "--out", dir.filePath("p.dcm")}, false, 120000);
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("is not a DICOM series"), refused.err.constData());
        QCOMPARE(test::runFovea({"movie", scene, "--orbit", "1", "--out", mp4}, false).code, 1);
        QCOMPARE(test::runFovea({"movie", scene, "--keyframes", "--out", mp4}, false).code, 1);
    }

    // `fovea movie A.json B.json --keyframes --frames 3`: the middle frame is
    // `fovea render`'s frame of the scene halfway (the camera slerped, the
    // TFs blended), byte for byte; written into a folder, the same frames
    // are a series of single-frame captures; keys of another size, and a
    // folder that holds files, are refused with nothing written.
    void theMovieCommandInterpolatesKeyframes() {
        writeSource("keys");
        const QDir dir(m_dir.path());
        const QString volume = dir.filePath("keys");
        const QString a = test::writeFile(
            dir, "key-a.json",
            QStringLiteral(R"({"volume": "%1", "mode": "cpu", "viewport": [40, 30]})")
                .arg(volume)
                .toUtf8());
        const QString b = test::writeFile(
            dir, "key-b.json",
            QStringLiteral(R"({"volume": "%1", "mode": "cpu", "viewport": [40, 30],
                "camera": {"position": [0, -400, 40], "focal_point": [0, 0, 0], "view_up": [0, 0, 1]},
                "tf": {"opacity": [[0, 0], [300, 0.4]], "color": [[0, 1, 0.5, 0], [300, 1, 1, 1]]}})")
                .arg(volume)
                .toUtf8());
        const QString dcm = dir.filePath("keys.dcm");
        const test::ProcessRun made = test::runFovea(
            {"movie", a, b, "--keyframes", "--frames", "3", "--out", dcm}, false, 120000);
        QVERIFY2(made.code == 0, made.err.constData());
        DcmFileFormat file;
        QVERIFY(file.loadFile(dcm.toLocal8Bit().constData()).good());
        DcmDataset& ds = *file.getDataset();
        QCOMPARE(stringOf(ds, DCM_NumberOfFrames), std::string("3"));
        const Uint8* pixels = nullptr;
        unsigned long count = 0;
        QVERIFY(ds.findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
        const size_t frameBytes = 40 * 30 * 3;

        const LoadedVolume loaded = loadVolume(volume);
        Scene keyA = Scene::load(a), keyB = Scene::load(b);
        keyA.camera = sceneCamera(keyA, *loaded.volume);
        const Scene halfway = interpolateScene(keyA, keyB, 0.5);
        QCOMPARE(*halfway.camera, interpolateCamera(*keyA.camera, *keyB.camera, 0.5));
        const QString halfwayScene = dir.filePath("halfway.json");
        halfway.save(halfwayScene);
        const QString png = dir.filePath("halfway.png");
        QCOMPARE(test::runFovea({"render", halfwayScene, "--out", png}, false, 120000).code, 0);
        const QImage still = QImage(png).convertToFormat(QImage::Format_RGB888);
        for (int y = 0; y < 30; ++y)
            QVERIFY(std::equal(pixels + frameBytes + y * 40 * 3,
                               pixels + frameBytes + (y + 1) * 40 * 3, still.constScanLine(y)));
        QVERIFY(!std::equal(pixels, pixels + frameBytes, pixels + frameBytes)); // it moved

        const QString series = dir.filePath("keys-series");
        const test::ProcessRun folder = test::runFovea(
            {"movie", a, b, "--keyframes", "--frames", "3", "--out", series}, false, 120000);
        QVERIFY2(folder.code == 0, folder.err.constData());
        const QStringList files = QDir(series).entryList(QDir::Files, QDir::Name);
        QCOMPARE(files, (QStringList{"IM00001.dcm", "IM00002.dcm", "IM00003.dcm"}));
        std::string seriesUid;
        for (int i = 0; i < 3; ++i) {
            DcmFileFormat single;
            QVERIFY(single.loadFile(QDir(series).filePath(files[i]).toLocal8Bit().constData()).good());
            DcmDataset& one = *single.getDataset();
            QCOMPARE(stringOf(one, DCM_SOPClassUID), std::string(UID_SecondaryCaptureImageStorage));
            QCOMPARE(stringOf(one, DCM_InstanceNumber), std::to_string(i + 1));
            QCOMPARE(stringOf(one, DCM_PatientName), std::string("Doe^Jane"));
            if (i == 0)
                seriesUid = stringOf(one, DCM_SeriesInstanceUID);
            QCOMPARE(stringOf(one, DCM_SeriesInstanceUID), seriesUid);
            const Uint8* framePixels = nullptr;
            QVERIFY(one.findAndGetUint8Array(DCM_PixelData, framePixels, &count).good());
            QVERIFY(std::equal(framePixels, framePixels + frameBytes, pixels + size_t(i) * frameBytes));
        }
        QVERIFY(QDir(dir).entryList({"keys-series.*.part"}, QDir::AllEntries).isEmpty());

        const test::ProcessRun full = test::runFovea(
            {"movie", a, b, "--keyframes", "--frames", "3", "--out", series}, false, 120000);
        QCOMPARE(full.code, 2);
        QVERIFY2(full.err.contains("is not an empty folder"), full.err.constData());
        QCOMPARE(QDir(series).entryList(QDir::Files).size(), 3);
        const QString wide = test::writeFile(
            dir, "key-wide.json",
            QStringLiteral(R"({"volume": "%1", "mode": "cpu", "viewport": [80, 30]})")
                .arg(volume)
                .toUtf8());
        const test::ProcessRun refused = test::runFovea(
            {"movie", a, wide, "--keyframes", "--out", dir.filePath("wide.mp4")}, false, 120000);
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("a movie's frames are of one size"), refused.err.constData());
        QVERIFY(!QFile::exists(dir.filePath("wide.mp4")));
    }

    void aSourceThatIsNoDicomImageIsRefused() {
        const QString text = QDir(m_dir.path()).filePath("notes.txt");
        QFile f(text);
        QVERIFY(f.open(QIODevice::WriteOnly) && f.write("not DICOM") > 0);
        f.close();
        SecondaryCapture capture;
        capture.sourceFile = text.toStdString();
        const std::vector<uint8_t> rgb = pattern(4, 4);
        const QString out = QDir(m_dir.path()).filePath("refused.dcm");
        try {
            writeSecondaryCapture(capture, rgb.data(), 4, 4, out.toStdString());
            QFAIL("a capture without a DICOM source was written");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("the source image " + text), e.what());
        }
        QVERIFY(!QFile::exists(out));
    }

    void aPathThatCannotBeWrittenLeavesNothing() {
        const std::vector<std::string> source = writeSource("series2");
        SecondaryCapture capture;
        capture.sourceFile = source.front();
        const std::vector<uint8_t> rgb = pattern(4, 4);
        const QString out = QDir(m_dir.path()).filePath("no/such/folder/x.dcm");
        try {
            writeSecondaryCapture(capture, rgb.data(), 4, 4, out.toStdString());
            QFAIL("a capture was written into a missing folder");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).startsWith("cannot write " + out), e.what());
        }
        try {
            writeSecondaryCapture(capture, rgb.data(), 0, 4,
                                  QDir(m_dir.path()).filePath("empty.dcm").toStdString());
            QFAIL("an empty capture was written");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("1 to 65535 pixels"), e.what());
        }
    }
};

QTEST_GUILESS_MAIN(TestSecondaryCapture)
#include "tst_secondarycapture.moc"
