// A full disk at every writer (issue 38, label faults): each write to a
// file system with no space left fails with an error in plain words that
// names what was not saved, leaves the previous file whole, and leaves no
// partial file that a later run would trust. The disk is a real one: a
// tmpfs of a few hundred KiB that the test mounts (it runs as root here and
// in CI) and fills, so the errors are the kernel's own ENOSPC.
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "ImageFile.h"
#include "Phantom.h"
#include "PacsClient.h"
#include "PacsSettings.h"
#include "Scene.h"
#include "StorageReceiver.h"
#include "StudyIndex.h"
#include "VolumeCache.h"
#include "VolumeRenderingPresets.h"

#include <QCoreApplication>
#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QTemporaryDir>
#include <QSettings>
#include <QTcpServer>
#include <QTest>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <sys/mount.h>
#include <unistd.h>

using namespace fovea;

namespace {

const QString NoSpace = QString::fromUtf8(std::strerror(ENOSPC)); // "No space left on device"

// A tmpfs of `kib` KiB mounted on a temporary folder, unmounted at the end.
class SmallDisk {
  public:
    explicit SmallDisk(int kib) {
        const QByteArray options = "size=" + QByteArray::number(kib) + "k";
        m_mounted = ::mount("tmpfs", QFile::encodeName(m_dir.path()).constData(), "tmpfs",
                            MS_NOSUID | MS_NODEV, options.constData()) == 0;
        if (!m_mounted)
            m_error = QString::fromUtf8(std::strerror(errno));
    }
    ~SmallDisk() {
        if (m_mounted)
            ::umount2(QFile::encodeName(m_dir.path()).constData(), MNT_DETACH);
    }
    bool mounted() const { return m_mounted; }
    const QString& error() const { return m_error; }
    QString path(const QString& name) const { return QDir(m_dir.path()).filePath(name); }
    // Writes a filler file until the disk refuses another byte (unbuffered:
    // a buffered file would hold back what it could not write).
    bool fill() {
        const int fd = ::open(QFile::encodeName(path("filler")).constData(),
                              O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd < 0)
            return false;
        const QByteArray block(4096, 'x');
        while (::write(fd, block.constData(), size_t(block.size())) > 0) {
        }
        const bool full = errno == ENOSPC;
        ::close(fd);
        return full;
    }
    void makeRoom() { QFile::remove(path("filler")); }
    // Files other than the filler and those named: what a failed write left.
    QStringList leftovers(const QStringList& expected) const {
        QStringList found;
        for (QDirIterator it(m_dir.path(), QDir::Files | QDir::Hidden,
                             QDirIterator::Subdirectories);
             it.hasNext();) {
            const QString name = QFileInfo(it.next()).fileName();
            if (name != "filler" && !expected.contains(name))
                found << name;
        }
        return found;
    }

  private:
    QTemporaryDir m_dir;
    bool m_mounted = false;
    QString m_error;
};

QByteArray bytesOf(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

} // namespace

class TestDiskFull : public QObject {
    Q_OBJECT
    std::unique_ptr<SmallDisk> m_disk;

    SmallDisk& disk() { return *m_disk; }

  private slots:
    void init() {
        m_disk = std::make_unique<SmallDisk>(512);
        if (!m_disk->mounted())
            QSKIP(qPrintable("cannot mount a tmpfs to fill (needs root): " + m_disk->error()));
    }
    void cleanup() { m_disk.reset(); }

    void aSceneSaveKeepsThePreviousFile() {
        const QString file = disk().path("scene.json");
        Scene before;
        before.volume = "phantom:tiny";
        before.save(file);
        const QByteArray saved = bytesOf(file);
        QVERIFY(disk().fill());
        Scene after = before;
        after.volume = "phantom:small";
        try {
            after.save(file);
            QFAIL("a scene was saved to a full disk");
        } catch (const SceneError& e) {
            const QString why = QString::fromUtf8(e.what());
            QVERIFY2(why.contains(file) && why.contains(NoSpace), qPrintable(why));
        }
        QCOMPARE(bytesOf(file), saved);
        QCOMPARE(Scene::load(file).volume, QString("phantom:tiny"));
        QCOMPARE(disk().leftovers({"scene.json"}), QStringList());
    }

    // QSettings on a full disk: the PACS settings say they were not saved,
    // and the previous file stays whole for the next start (this process
    // keeps the new values in QSettings' memory until it ends).
    void thePacsSettingsSayTheyWereNotSaved() {
        QCoreApplication::setOrganizationName("FoveaTests");
        QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, disk().path("config"));
        PacsPreferences kept;
        kept.nodes = {{"Kept", *parsePacsNode("ORTHANC@127.0.0.1:4242")}};
        QCOMPARE(savePacsPreferences(kept), QString());
        const QString file = QSettings().fileName();
        const QByteArray saved = bytesOf(file);
        QVERIFY(saved.contains("Kept"));
        QVERIFY(disk().fill());
        PacsPreferences lost = kept;
        lost.nodes.append({"Lost", *parsePacsNode("OTHER@127.0.0.1:104")});
        lost.ownAeTitle = "CHANGED";
        const QString error = savePacsPreferences(lost);
        QVERIFY2(error.contains("the PACS settings were not saved") && error.contains(disk().path("config")),
                 qPrintable(error));
        QCOMPARE(bytesOf(file), saved); // the next start reads the previous settings, whole
    }

    void aPresetSaveKeepsThePreviousList() {
        const QString file = disk().path("presets/volume-rendering.json");
        UserPresets presets(file);
        QVERIFY(presets.save({"Kept", "CT", TransferFunction(), false, Blend::Composite, {}})
                    .isEmpty());
        const QByteArray saved = bytesOf(file);
        QVERIFY(disk().fill());
        const QString error =
            presets.save({"Lost", "CT", TransferFunction(), false, Blend::Mip, {}});
        QVERIFY2(error.contains(file) && error.contains(NoSpace), qPrintable(error));
        QCOMPARE(presets.presets().size(), 1); // nor kept in memory
        QCOMPARE(bytesOf(file), saved);
        QCOMPARE(disk().leftovers({"volume-rendering.json"}), QStringList());
    }

    void anImageWriteKeepsThePreviousImage() {
        const QString file = disk().path("frame.png");
        QImage first(64, 64, QImage::Format_RGB888);
        first.fill(Qt::red);
        QVERIFY(writeImageFile(first, file).isEmpty());
        QVERIFY(disk().fill());
        QImage second(512, 512, QImage::Format_RGB888);
        for (int y = 0; y < second.height();
             ++y) // noise: it does not compress into the last few bytes
            for (int x = 0; x < second.width(); ++x)
                second.setPixel(x, y,
                                qRgb((x * 7919 + y * 104729) & 255, (x * y) & 255, (x ^ y) & 255));
        const QString error = writeImageFile(second, file);
        QVERIFY2(error.contains(file) && error.contains(NoSpace), qPrintable(error));
        QCOMPARE(QImage(file).convertToFormat(QImage::Format_RGB888), first);
        QCOMPARE(disk().leftovers({"frame.png"}), QStringList());
    }

    // `fovea render` on a full disk: exit 2, the reason on stderr, the
    // previous frame kept.
    void theRenderCommandSaysWhatWasNotSaved() {
        QTemporaryDir scratch;
        const QString scene =
            test::writeFile(QDir(scratch.path()), "scene.json",
                            R"({"volume": "phantom:tiny", "viewport": [160, 120], "mode": "cpu"})");
        const QString frame = disk().path("frame.png");
        QImage previous(8, 8, QImage::Format_RGB888);
        previous.fill(Qt::blue);
        QVERIFY(writeImageFile(previous, frame).isEmpty());
        QVERIFY(disk().fill());
        const test::ProcessRun run =
            test::runFovea({"render", scene, "--out", frame}, false, 120000);
        QCOMPARE(run.code, 2);
        const QString err = QString::fromUtf8(run.err);
        QVERIFY2(err.contains("cannot write " + frame) && err.contains(NoSpace), qPrintable(err));
        QCOMPARE(QImage(frame).convertToFormat(QImage::Format_RGB888), previous);
        QCOMPARE(disk().leftovers({"frame.png"}), QStringList());
    }

    // A volume beyond the memory budget, cached on a disk without room for
    // it: a plain error before a byte is decoded, no part file left.
    void theVolumeCacheRefusesAFullDiskUpFront() {
        const VoxelStoragePolicy saved = voxelStoragePolicy();
        setVoxelStoragePolicy({1, disk().path("").toStdString(), disk().path("").toStdString()});
        VolumeGeometry geometry;
        geometry.dims = {64, 64, 64}; // 512 KiB of voxels on a 512 KiB disk
        try {
            CachedVolume cached("diskfull-test", geometry);
            setVoxelStoragePolicy(saved);
            QFAIL("a cache file was made on a full disk");
        } catch (const InputError& e) {
            setVoxelStoragePolicy(saved);
            const QString why = QString::fromUtf8(e.what());
            QVERIFY2(why.contains("needs") && why.contains("free"), qPrintable(why));
        }
        QCOMPARE(disk().leftovers({}), QStringList());
    }

    // Fovea's storage SCP on a full disk: with its reserve it refuses the
    // images up front, in words; without one, the kernel's ENOSPC fails the
    // image, and neither leaves a part file or a partial image.
    void theReceiverRefusesWhatTheDiskCannotHold() {
        QTemporaryDir elsewhere;
        const std::vector<std::string> images =
            writeDicomSeries(makePhantom(PhantomSize::Tiny), elsewhere.filePath("ct").toStdString(), {});
        const QString out = disk().path("retrieved");
        QVERIFY(QDir().mkpath(out));
        for (const int64_t reserve : {int64_t(256) << 20, int64_t(0)}) {
            if (reserve == 0)
                QVERIFY(disk().fill());
            QTcpServer probe;
            QVERIFY(probe.listen(QHostAddress::LocalHost, 0));
            const uint16_t port = uint16_t(probe.serverPort());
            probe.close();
            ReceiverLimits limits;
            limits.keepFreeBytes = reserve;
            StorageReceiver receiver("FOVEA", port, out.toStdString(), limits);
            receiver.start();
            const StoreResult sent = storeFiles(*parsePacsNode("FOVEA@127.0.0.1:" + std::to_string(port)), {},
                                                {images.begin(), images.begin() + 2});
            receiver.finish();
            QCOMPARE(sent.stored, 0);
            QCOMPARE(receiver.received(), 0);
            if (reserve > 0)
                QVERIFY2(receiver.refusal().find("is full (256 MiB are kept free)") != std::string::npos,
                         receiver.refusal().c_str());
            QCOMPARE(QDir(out).entryList(QDir::Files | QDir::Hidden), QStringList());
        }
    }

    // The study index on a full disk: the re-scan fails in words, the index
    // keeps every row it held, and the next re-scan with room finds the rest.
    void theStudyIndexKeepsWhatItHeld() {
        QTemporaryDir studies;
        const Volume tiny = makePhantom(PhantomSize::Tiny);
        DicomWriteOptions first;
        first.patientName = "Full^Disk";
        first.seriesUid = "1.2.826.0.1.3680043.10.1038.1";
        writeDicomSeries(tiny, QDir(studies.path()).filePath("a").toStdString(), first);
        const QString database = disk().path("studies.sqlite");
        {
            StudyIndex index(database);
            index.addFolder(studies.path());
            index.rescan(studies.path());
            QCOMPARE(index.series().size(), size_t(1));
        }
        DicomWriteOptions second = first;
        second.seriesUid = "1.2.826.0.1.3680043.10.1038.2";
        second.studyUid = "1.2.826.0.1.3680043.10.1038.20";
        writeDicomSeries(tiny, QDir(studies.path()).filePath("b").toStdString(), second);
        QVERIFY(disk().fill());
        {
            StudyIndex index(database);
            try {
                index.rescan(studies.path());
                QFAIL("a re-scan was saved to a full disk");
            } catch (const StudyIndexError& e) {
                const QString why = QString::fromUtf8(e.what());
                QVERIFY2(why.contains("was not saved") && why.contains("full", Qt::CaseInsensitive),
                         qPrintable(why));
                qInfo("%s", qPrintable(why));
            }
            QCOMPARE(index.series().size(), size_t(1)); // what it held
        }
        disk().makeRoom();
        StudyIndex index(database);
        index.rescan(studies.path());
        QCOMPARE(index.series().size(), size_t(2));
    }
};

QTEST_GUILESS_MAIN(TestDiskFull)
#include "tst_diskfull.moc"
