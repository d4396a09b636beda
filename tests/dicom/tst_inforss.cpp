// `fovea info` on hostile files, as a process, the way a user meets them:
// every file under 1 MB of the DICOM fuzz corpus (the writers' seeds and
// the bad-input shapes) and the volume-file bombs built here ends with exit
// 0 or 2, never a signal, within 30 s, and with a peak resident set under
// 256 MiB. Runs on the release build (label rss): an ASan build's shadow
// memory would measure the sanitizer, not Fovea.
#include "DicomBytes.h"

#include <QDir>
#include <QElapsedTimer>
#include <QDirIterator>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <vector>

class TestInfoRss : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    struct Outcome {
        int code = -1;   // exit code, or -signal
        long peakKib = 0;
        bool timedOut = false;
    };

    static Outcome runInfo(const QString& path) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::freopen("/dev/null", "w", stdout);
            ::freopen("/dev/null", "w", stderr);
            ::unsetenv("DISPLAY");
            ::execl(FOVEA_BINARY, FOVEA_BINARY, "info", path.toLocal8Bit().constData(), nullptr);
            ::_exit(127);
        }
        Outcome o;
        int status = 0;
        rusage usage{};
        for (int waited = 0; waited < 3000; ++waited) { // 30 s
            if (::wait4(pid, &status, WNOHANG, &usage) == pid) {
                o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
                o.peakKib = usage.ru_maxrss;
                return o;
            }
            ::usleep(10000);
        }
        ::kill(pid, SIGKILL);
        ::wait4(pid, &status, 0, &usage);
        o.timedOut = true;
        return o;
    }

    QString write(const QString& name, const QByteArray& bytes) {
        QFile f(m_dir.filePath(name));
        if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size())
            qFatal("cannot write %s", qPrintable(f.fileName()));
        return f.fileName();
    }

    static void check(const QString& path, bool mustRefuse) {
        const Outcome o = runInfo(path);
        const QString what = QFileInfo(path).fileName();
        QVERIFY2(!o.timedOut, qPrintable(what + ": timed out"));
        QVERIFY2(mustRefuse ? o.code == 2 : o.code == 0,
                 qPrintable(what + QString(": exit %1").arg(o.code)));
        QVERIFY2(o.peakKib < 256 * 1024, qPrintable(what + QString(": peak RSS %1 MiB").arg(o.peakKib / 1024)));
        qInfo("%s: exit %d, peak RSS %ld MiB", qPrintable(what), o.code, o.peakKib / 1024);
    }

  private slots:
    void dicomCorpusFiles() {
        QDirIterator it(FOVEA_SOURCE_DIR "/tests/fuzz/corpus/fuzz_dicom_file", QDir::Files);
        int files = 0;
        while (it.hasNext()) {
            const QString path = it.next();
            if (QFileInfo(path).size() >= 1000000)
                continue;
            ++files;
            // The writers' seeds and load-* load; the bad-input shapes (bytes-*) and the
            // fuzzers' findings (finding-*) are refused.
            const QString name = QFileInfo(path).fileName();
            check(path, !name.startsWith("writer-") && !name.startsWith("load-"));
        }
        QVERIFY(files >= 10);
    }

    // A 197-byte header-only MetaImage declaring 1024 x 1024 x 512 doubles:
    // it zero-filled 4 GiB and then exited 0 with the zeros as data.
    void headerOnlyMetaImageBomb() {
        check(write("bomb.mha", "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                                "DimSize = 1024 1024 512\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n"),
              true);
    }

    // A deflated file under 1 MB whose dataset inflates to 100 MiB: it took
    // ~1 GiB (inflated whole, parsed twice); now refused by the nesting
    // scan's inflated size, in constant memory.
    void deflatedBomb() {
        fovea::test::ImageSpec spec;
        spec.privateBlob = QByteArray(100 << 20, '\0');
        const QByteArray bytes = fovea::test::deflatedFile(fovea::test::ctDataset(spec));
        spec.privateBlob.clear();
        QVERIFY(bytes.size() < 1000000);
        check(write("deflated-bomb.dcm", bytes), true);
    }

    // A FIFO as the path: it blocked open() for ever; refused within 1 s.
    void fifoIsRefusedAtOnce() {
        const QString fifo = m_dir.filePath("fifo.dcm");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        QElapsedTimer timer;
        timer.start();
        check(fifo, true);
        QVERIFY2(timer.elapsed() < 1000, qPrintable(QString("%1 ms").arg(timer.elapsed())));
    }

    // Spacing 0 in a MetaImage: refused before the renderer sees it.
    void zeroSpacingMetaImage() {
        QByteArray mha = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                         "DimSize = 2 2 2\nElementSpacing = 0 1 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
        mha.append(QByteArray(16, '\0'));
        check(write("zero-spacing.mha", mha), true);
    }
};

QTEST_GUILESS_MAIN(TestInfoRss)
#include "tst_inforss.moc"
