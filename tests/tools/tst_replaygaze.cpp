// The replay source: the CSV format, errors with line numbers, and
// deterministic playback on the file's time stamps.
#include "ReplayCsv.h"
#include "ReplayGazeSource.h"

#include <QBuffer>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

namespace {

constexpr int Patience = 20000; // ms; generous for a loaded machine

ReplayCsv parse(const QByteArray& text) {
    QBuffer buffer;
    buffer.setData(text);
    buffer.open(QIODevice::ReadOnly);
    return parseReplayCsv(buffer);
}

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
        const ReplayCsv csv = parse("t, x, y, valid\r\n0.0,0.1,0.2,1\r\n\r\n0.5,0.3,0.4,true\r\n"
                                    "0.5,,,0\r\n1.25,0.9,0.8,FALSE\r\n");
        QVERIFY(csv.fatal.isEmpty());
        QVERIFY2(csv.errors.isEmpty(), qPrintable(csv.errors.join("; ")));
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
                                    "0.05,0.1,0.2,1\n"  // 6: backwards
                                    "0.3,nan,0.2,1\n"   // 7: x
                                    "0.4,0.5,0.5,1\n"); // 8
        QVERIFY(csv.fatal.isEmpty());
        QCOMPARE(csv.samples.size(), 2);
        QCOMPARE(csv.errors.size(), 5);
        const char* expected[] = {"line 3:", "line 4:", "line 5:", "line 6:", "line 7:"};
        for (int i = 0; i < 5; ++i)
            QVERIFY2(csv.errors[i].startsWith(expected[i]), qPrintable(csv.errors[i]));
        QVERIFY(csv.errors[1].contains("4 fields"));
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
