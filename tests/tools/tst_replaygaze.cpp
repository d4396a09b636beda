// The replay source: the CSV format, errors with line numbers, and
// deterministic playback on the file's time stamps.
#include "ReplayCsv.h"
#include "ReplayGazeSource.h"

#include <QBuffer>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <cmath>
#include <iterator>

using namespace fovea;

namespace {

constexpr int Patience = 20000; // ms; generous for a loaded machine

ReplayCsv parse(const QByteArray& text, const ReplayCsvLimits& limits = {}) {
    QBuffer buffer;
    buffer.setData(text);
    buffer.open(QIODevice::ReadOnly);
    return parseReplayCsv(buffer, limits);
}

// Bytes that come like a pipe's: no size up front.
class Pipe : public QIODevice {
  public:
    explicit Pipe(QByteArray bytes) : m_bytes(std::move(bytes)) { open(QIODevice::ReadOnly); }
    bool isSequential() const override { return true; }
    qint64 bytesAvailable() const override { return m_bytes.size() - m_read + QIODevice::bytesAvailable(); }

  protected:
    qint64 readData(char* data, qint64 maxSize) override {
        const qint64 n = std::min(maxSize, m_bytes.size() - m_read);
        std::copy_n(m_bytes.constData() + m_read, n, data);
        m_read += n;
        return n;
    }
    qint64 writeData(const char*, qint64) override { return -1; }

  private:
    QByteArray m_bytes;
    qint64 m_read = 0;
};

struct Recording {
    QList<GazeSample> samples;
    QStringList errors;
    QList<double> receivedAt; // seconds since before open()
};

// Plays PATH to its end and records what came out into r (a QTRY_ check:
// callers return when QTest::currentTestFailed()).
void play(const QString& path, Recording& r) {
    ReplayGazeSource source(path);
    QElapsedTimer clock;
    QObject::connect(&source, &GazeSource::sampleReady, &source, [&](const GazeSample& s) {
        r.samples << s;
        r.receivedAt << double(clock.nsecsElapsed()) * 1e-9;
    });
    QObject::connect(&source, &GazeSource::errorOccurred, &source,
                     [&](const QString& message) { r.errors << message; });
    clock.start();
    QVERIFY2(source.open(), qPrintable(source.errorString()));
    QTRY_VERIFY_WITH_TIMEOUT(source.state() == GazeSource::State::Finished, Patience);
}

} // namespace

class TestReplayGaze : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    QString write(const char* name, const QByteArray& text) {
        QFile f(m_dir.filePath(name));
        if (!f.open(QIODevice::WriteOnly))
            return {};
        f.write(text);
        return f.fileName();
    }

    static QByteArray walk(int rows) {
        QByteArray csv = "t,x,y,valid\n";
        for (int i = 0; i < rows; ++i)
            csv += QByteArray::number(1.0 + i * 0.01) + ',' + QByteArray::number(0.1 + i * 0.02) + ',' +
                   QByteArray::number(0.9 - i * 0.02) + ',' + (i % 7 == 3 ? "0" : "1") + '\n';
        return csv;
    }

  private slots:
    void parsesTheFormat() {
        // Equal times are kept (GazeRecorder writes them: a burst, a restart).
        const ReplayCsv csv = parse("t, x, y, valid\r\n0.0,0.1,0.2,1\r\n\r\n0.5,0.3,0.4,true\r\n"
                                    "0.5,,,0\r\n1.25,0.9,0.8,FALSE\r\n");
        QVERIFY(csv.fatal.isEmpty());
        QVERIFY2(csv.errors.isEmpty(), qPrintable(csv.errors.join("; ")));
        QCOMPARE(csv.malformedRows, 0);
        QCOMPARE(csv.timeSkippedRows, 0);
        QCOMPARE(csv.samples.size(), 4);
        QCOMPARE(csv.samples[1].t, 0.5);
        QCOMPARE(csv.samples[1].x, 0.3);
        QCOMPARE(csv.samples[1].y, 0.4);
        QVERIFY(csv.samples[1].valid);
        QVERIFY(!csv.samples[2].valid); // empty position allowed when invalid
        QVERIFY(!csv.samples[3].valid);
    }

    void malformedRowsAreReportedWithLineNumbers() {
        const ReplayCsv csv = parse("t,x,y,valid\n"
                                    "0.1,0.1,0.2,1\n"   // 2
                                    "abc,0.1,0.2,1\n"   // 3: t
                                    "0.1,0.1,1\n"       // 4: fields
                                    "0.2,0.1,0.2,2\n"   // 5: valid
                                    "0.05,0.1,0.2,1\n"  // 6: backwards, counted apart
                                    "0.3,nan,0.2,1\n"   // 7: x
                                    "0.4,0.5,0.5,1\n"); // 8
        QVERIFY(csv.fatal.isEmpty());
        QCOMPARE(csv.samples.size(), 2);
        QCOMPARE(csv.errors.size(), 4);
        QCOMPARE(csv.malformedRows, 4);
        QCOMPARE(csv.timeSkippedRows, 1);
        const char* expected[] = {"line 3:", "line 4:", "line 5:", "line 7:"};
        for (int i = 0; i < 4; ++i)
            QVERIFY2(csv.errors[i].startsWith(expected[i]), qPrintable(csv.errors[i]));
        QVERIFY(csv.errors[1].contains("4 fields"));
    }

    void badTimesAreSkippedAndCounted() {
        const ReplayCsv csv = parse("t,x,y,valid\n"
                                    "1.0,0.1,0.1,1\n"
                                    "0.5,0.2,0.2,1\n"   // back in time
                                    "nan,0.2,0.2,1\n"   // not finite
                                    "inf,0.2,0.2,1\n"
                                    "-inf,0.2,0.2,0\n"
                                    "1.0,0.3,0.3,1\n"   // equal: kept
                                    "0.99,0.3,0.3,1\n"  // back again
                                    "2.0,0.4,0.4,1\n");
        QVERIFY(csv.fatal.isEmpty());
        QVERIFY2(csv.errors.isEmpty(), qPrintable(csv.errors.join("; ")));
        QCOMPARE(csv.timeSkippedRows, 5);
        QCOMPARE(csv.samples.size(), 3);
        QCOMPARE(csv.samples[1].x, 0.3);
        QCOMPARE(csv.samples[2].t, 2.0);
    }

    void denormalTimeStepsParse() {
        // Finite and increasing: the parser keeps them; the smoother copes.
        const ReplayCsv csv = parse("t,x,y,valid\n0,0.1,0.1,1\n1e-310,0.9,0.9,1\n2e-310,0.1,0.1,1\n");
        QVERIFY2(csv.errors.isEmpty(), qPrintable(csv.errors.join("; ")));
        QCOMPARE(csv.samples.size(), 3);
        QVERIFY(csv.samples[1].t > 0 && csv.samples[1].t < 1e-300);
    }

    void tenMegabytesOfMalformedRowsStayBounded() {
        // One shape per kind of damage, repeated to 10 MB.
        const QByteArray shapes[] = {"garbage\n", "1,2,3\n", "abc,0.1,0.2,1\n", "9,0.1,0.2,maybe\n",
                                     "9,nan,0.2,1\n", "9,0.1,,1\n", "\xff\xfe,\x01,\x02,\x03\n"};
        QByteArray csv = "t,x,y,valid\n0,0.5,0.5,1\n";
        csv.reserve(10 << 20);
        qsizetype bad = 0;
        for (qsizetype i = 0; csv.size() < (10 << 20); ++i, ++bad)
            csv += shapes[i % qsizetype(std::size(shapes))];
        csv += "10,0.6,0.6,1\n";
        QElapsedTimer clock;
        clock.start();
        const ReplayCsv r = parse(csv);
        QVERIFY(r.fatal.isEmpty());
        QCOMPARE(r.samples.size(), 2);
        QCOMPARE(r.errors.size(), ReplayCsvLimits{}.maxErrors);
        QCOMPARE(r.malformedRows, bad);
        QVERIFY2(r.errors[0].startsWith("line 3:"), qPrintable(r.errors[0]));
        QVERIFY2(r.errors[19].startsWith("line 22:"), qPrintable(r.errors[19]));
        qsizetype kept = 0;
        for (const QString& e : r.errors)
            kept += e.size();
        QVERIFY2(kept < 20 * 200, qPrintable(QString::number(kept)));
        qInfo("%lld malformed rows in %lld ms", qlonglong(bad), qlonglong(clock.elapsed()));
    }

    void anOverLongLineIsOneErrorAndSkipped() {
        QByteArray csv = "t,x,y,valid\n0,0.5,0.5,1\n";
        csv += QByteArray(3 << 20, ',') + "\n";   // line 3: 3 MB of commas
        csv += "1,0.6,0.6,1\n";                    // line 4
        csv += "2," + QByteArray(5000, '7') + ",0.5,1\n"; // line 5: just over
        csv += "3,0.7,0.7,1\n";                    // line 6
        csv += QByteArray(10000, 'x');              // line 7: no end at all
        const ReplayCsv r = parse(csv);
        QVERIFY(r.fatal.isEmpty());
        QCOMPARE(r.samples.size(), 3);
        QCOMPARE(r.samples[2].x, 0.7);
        QCOMPARE(r.malformedRows, 3);
        QCOMPARE(r.errors.size(), 3);
        QVERIFY2(r.errors[0].startsWith("line 3: longer than 4096"), qPrintable(r.errors[0]));
        QVERIFY2(r.errors[1].startsWith("line 5:"), qPrintable(r.errors[1]));
        QVERIFY2(r.errors[2].startsWith("line 7:"), qPrintable(r.errors[2]));
        // Exactly at the limit is still a line.
        const QByteArray full = "4," + QByteArray(4096 - 9, '0') + "1,0.5,1";
        QCOMPARE(full.size(), 4096);
        QCOMPARE(parse("t,x,y,valid\n" + full + "\r\n").samples.size(), 1);
        QCOMPARE(parse("t,x,y,valid\n" + full).samples.size(), 1);
        const ReplayCsv over = parse("t,x,y,valid\n" + full + "0\r\n");
        QCOMPARE(over.malformedRows, 1);
        QVERIFY2(over.errors.value(0).contains("longer than"), qPrintable(over.errors.value(0)));
    }

    void anOverLongHeaderIsFatalAndNotRead() {
        const ReplayCsv r = parse(QByteArray(1 << 20, 't'));
        QVERIFY(r.fatal.contains("header"));
        QVERIFY(r.fatal.size() < 200);
    }

    void sizeAndSampleCapsAreFatal() {
        QByteArray csv = "t,x,y,valid\n";
        for (int i = 0; i < 100; ++i)
            csv += QByteArray::number(i) + ",0.5,0.5,1\n";
        QCOMPARE(parse(csv).samples.size(), 100);

        ReplayCsvLimits small;
        small.maxFileBytes = csv.size() - 1;
        const ReplayCsv file = parse(csv, small);
        QVERIFY2(file.fatal.contains("larger than"), qPrintable(file.fatal));
        QVERIFY(file.samples.isEmpty());
        // A pipe has no size up front: the cap holds as it is read.
        Pipe pipe(csv);
        const ReplayCsv piped = parseReplayCsv(pipe, small);
        QVERIFY2(piped.fatal.contains("larger than"), qPrintable(piped.fatal));
        QVERIFY(piped.samples.isEmpty());
        small.maxFileBytes = csv.size();
        QCOMPARE(parse(csv, small).samples.size(), 100);
        Pipe whole(csv);
        QCOMPARE(parseReplayCsv(whole, small).samples.size(), 100);

        ReplayCsvLimits few;
        few.maxSamples = 99;
        const ReplayCsv many = parse(csv, few);
        QVERIFY2(many.fatal.contains("more than 99 samples"), qPrintable(many.fatal));
        QVERIFY(many.samples.isEmpty());
    }

    void aWrongHeaderIsFatal() {
        QVERIFY(parse("time,x,y,valid\n0,0,0,1\n").fatal.contains("header"));
        QVERIFY(parse("").fatal.contains("header"));
        QVERIFY(parse("\x00\x01\x02 binary").fatal.contains("line 1"));
    }

    void openFailsWithoutAFileOrSamples() {
        ReplayGazeSource missing(m_dir.filePath("missing.csv"));
        QVERIFY(!missing.open());
        QVERIFY(missing.errorString().contains("missing.csv"));
        QCOMPARE(missing.state(), GazeSource::State::Closed);
        ReplayGazeSource empty(write("empty.csv", "t,x,y,valid\n"));
        QVERIFY(!empty.open());
        QVERIFY(empty.errorString().contains("no samples"));
        ReplayGazeSource header(write("header.csv", "a,b\n1,2\n"));
        QVERIFY(!header.open());
        QVERIFY(header.errorString().contains("header"));
    }

    void playsTheFileInOrderOnItsTimeStamps() {
        const QString path = write("walk.csv", walk(30));
        Recording r;
        play(path, r);
        if (QTest::currentTestFailed())
            return;
        QVERIFY2(r.errors.isEmpty(), qPrintable(r.errors.join("; ")));
        QCOMPARE(r.samples.size(), 30);
        for (int i = 0; i < 30; ++i) {
            // t counts from the first row; nothing comes before its time.
            QCOMPARE(r.samples[i].t, (1.0 + i * 0.01) - 1.0);
            QCOMPARE(r.samples[i].x, 0.1 + i * 0.02);
            QCOMPARE(r.samples[i].valid, i % 7 != 3);
            QVERIFY2(r.receivedAt[i] >= r.samples[i].t,
                     qPrintable(QString("row %1 came at %2 s").arg(i).arg(r.receivedAt[i])));
        }
    }

    void theSameFileGivesTheSameSequence() {
        const QString path = write("again.csv", walk(25));
        Recording first;
        play(path, first);
        if (QTest::currentTestFailed())
            return;
        Recording second;
        play(path, second);
        if (QTest::currentTestFailed())
            return;
        QCOMPARE(first.samples.size(), 25);
        QCOMPARE(second.samples.size(), first.samples.size());
        for (qsizetype i = 0; i < first.samples.size(); ++i) {
            QCOMPARE(second.samples[i].t, first.samples[i].t);
            QCOMPARE(second.samples[i].x, first.samples[i].x);
            QCOMPARE(second.samples[i].y, first.samples[i].y);
            QCOMPARE(second.samples[i].valid, first.samples[i].valid);
        }
    }

    void malformedRowsAreReportedAndTheRestPlays() {
        const QString path = write("bad.csv", "t,x,y,valid\n0,0.5,0.5,1\nbroken\n0.02,0.6,0.6,1\n");
        Recording r;
        play(path, r);
        if (QTest::currentTestFailed())
            return;
        QCOMPARE(r.samples.size(), 2);
        QCOMPARE(r.errors.size(), 1);
        QVERIFY2(r.errors[0].contains("line 3"), qPrintable(r.errors[0]));
    }

    void manyBadRowsAreSummarised() {
        QByteArray csv = "t,x,y,valid\n0,0.5,0.5,1\n";
        for (int i = 0; i < 100; ++i)
            csv += "x\n";
        Recording r;
        play(write("many.csv", csv), r);
        if (QTest::currentTestFailed())
            return;
        QCOMPARE(r.samples.size(), 1);
        QVERIFY(r.errors.size() <= 21);
        QVERIFY(r.errors.last().contains("80 more"));
    }

    void badTimesAreReportedAsOneCount() {
        QByteArray csv = "t,x,y,valid\n5,0.5,0.5,1\n";
        for (int i = 0; i < 12; ++i)
            csv += "1,0.5,0.5,1\n";
        csv += "nan,0.5,0.5,1\n6,0.5,0.5,1\n";
        Recording r;
        play(write("clock.csv", csv), r);
        if (QTest::currentTestFailed())
            return;
        QCOMPARE(r.samples.size(), 2);
        QCOMPARE(r.errors.size(), 1);
        QVERIFY2(r.errors[0].contains("13 rows skipped: time"), qPrintable(r.errors[0]));
    }

    void timesTooFarApartEndTheRecording() {
        // 1e308 - (-1e308) overflows: that row could never come due.
        Recording r;
        play(write("far.csv", "t,x,y,valid\n-1e308,0.5,0.5,1\n1e308,0.6,0.6,1\n"), r);
        if (QTest::currentTestFailed())
            return;
        QCOMPARE(r.samples.size(), 1);
        QCOMPARE(r.samples[0].t, 0.0);
    }

    void closeStopsPlayback() {
        QByteArray csv = "t,x,y,valid\n0,0.5,0.5,1\n30,0.5,0.5,1\n";
        ReplayGazeSource source(write("long.csv", csv));
        int count = 0;
        connect(&source, &GazeSource::sampleReady, this, [&] { ++count; });
        QVERIFY(source.open());
        QTRY_COMPARE_WITH_TIMEOUT(count, 1, Patience);
        source.close();
        QCOMPARE(source.state(), GazeSource::State::Closed);
        QTest::qWait(100);
        QCOMPARE(count, 1);
    }
};

QTEST_GUILESS_MAIN(TestReplayGaze)
#include "tst_replaygaze.moc"
