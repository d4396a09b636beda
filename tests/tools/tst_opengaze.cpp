// The Open Gaze API client against a fake tracker on 127.0.0.1: the enable
// commands, records split anywhere, malformed records, drops and reconnects.
#include "OpenGazeRecord.h"
#include "OpenGazeSource.h"

#include <QPointer>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTest>

#include <algorithm>
#include <memory>

using namespace fovea;
using namespace std::chrono_literals;

namespace {

constexpr int Patience = 20000; // ms; generous for a loaded machine

const QByteArray EnablePog = "<SET ID=\"ENABLE_SEND_POG_FIX\" STATE=\"1\" />\r\n";
const QByteArray EnableData = "<SET ID=\"ENABLE_SEND_DATA\" STATE=\"1\" />\r\n";

QByteArray rec(double x, double y, int v) {
    return QStringLiteral("<REC TIME=\"1.5\" FPOGX=\"%1\" FPOGY=\"%2\" FPOGS=\"0.1\" FPOGD=\"0.2\" "
                          "FPOGID=\"7\" FPOGV=\"%3\" />\r\n")
        .arg(x)
        .arg(y)
        .arg(v)
        .toUtf8();
}

// A tracker that accepts connections, records what clients send and sends
// what the test asks.
class FakeTracker : public QObject {
  public:
    bool listen(quint16 port = 0) {
        connect(&m_server, &QTcpServer::newConnection, this, [this] {
            while (QTcpSocket* s = m_server.nextPendingConnection()) {
                m_client = s;
                m_received.append(QByteArray());
                ++m_connections;
                const qsizetype index = m_received.size() - 1;
                connect(s, &QTcpSocket::readyRead, this, [this, s, index] { m_received[index] += s->readAll(); });
            }
        });
        return m_server.listen(QHostAddress::LocalHost, port);
    }
    quint16 port() const { return m_server.serverPort(); }
    void stopListening() { m_server.close(); }
    void send(const QByteArray& bytes) {
        QVERIFY(m_client);
        m_client->write(bytes);
        m_client->flush();
    }
    // Closes the current connection from the tracker's side.
    void drop() {
        QVERIFY(m_client);
        m_client->disconnectFromHost();
    }
    int connections() const { return m_connections; }
    // What the client sent on connection `index`.
    QByteArray received(qsizetype index) const { return index < m_received.size() ? m_received[index] : QByteArray(); }

  private:
    QTcpServer m_server;
    QPointer<QTcpSocket> m_client;
    QList<QByteArray> m_received;
    int m_connections = 0;
};

struct Client {
    std::unique_ptr<OpenGazeSource> source;
    QList<GazeSample> samples;
    QStringList errors;
    QList<GazeSource::State> states;
};

std::unique_ptr<Client> client(quint16 port) {
    auto c = std::make_unique<Client>();
    c->source = std::make_unique<OpenGazeSource>(QStringLiteral("127.0.0.1"), port);
    c->source->setTiming({50ms, 400ms, 5000ms}); // quick retries keep the test short
    Client* raw = c.get();
    QObject::connect(c->source.get(), &GazeSource::sampleReady, c->source.get(),
                     [raw](const GazeSample& s) { raw->samples << s; });
    QObject::connect(c->source.get(), &GazeSource::errorOccurred, c->source.get(),
                     [raw](const QString& e) { raw->errors << e; });
    QObject::connect(c->source.get(), &GazeSource::stateChanged, c->source.get(),
                     [raw](GazeSource::State s) { raw->states << s; });
    return c;
}

} // namespace

class TestOpenGaze : public QObject {
    Q_OBJECT
  private slots:
    void parsesRecords() {
        const OpenGazeRecord r = parseOpenGazeRecord(rec(0.25, 0.75, 1).trimmed());
        QCOMPARE(r.kind, OpenGazeRecord::Kind::Gaze);
        QCOMPARE(r.x, 0.25);
        QCOMPARE(r.y, 0.75);
        QVERIFY(r.valid);
        QVERIFY(!parseOpenGazeRecord(rec(0.25, 0.75, 0).trimmed()).valid);
        QCOMPARE(parseOpenGazeRecord("<ACK ID=\"ENABLE_SEND_DATA\" STATE=\"1\" />").kind, OpenGazeRecord::Kind::Ack);
        QCOMPARE(parseOpenGazeRecord("<NACK ID=\"NOPE\" />").kind, OpenGazeRecord::Kind::Nack);
        QCOMPARE(parseOpenGazeRecord("<REC CNT=\"3\" />").kind, OpenGazeRecord::Kind::Ignored);
        QCOMPARE(parseOpenGazeRecord("<CAL ID=\"CALIB_RESULT\" />").kind, OpenGazeRecord::Kind::Ignored);
        for (const QByteArray& bad : {QByteArray("garbage"), QByteArray("<REC FPOGX=\"0.5"),
                                      QByteArray("<REC FPOGX=\"abc\" FPOGY=\"0.5\" FPOGV=\"1\" />"),
                                      QByteArray("<REC FPOGX=\"0.5\" FPOGV=\"1\" />"),
                                      QByteArray("<REC FPOGX=\"0.5\" FPOGY=\"0.5\" FPOGV=\"7\" />"),
                                      QByteArray("<REC FPOGX=\"inf\" FPOGY=\"0.5\" FPOGV=\"1\" />"),
                                      QByteArray("<REC FPOGX=\"0.5\" FPOGY=\"nan\" FPOGV=\"1\" />"),
                                      QByteArray("<REC FPOGX=\"-inf\" FPOGY=\"NaN\" FPOGV=\"0\" />"),
                                      QByteArray("<REC FPOGX=\"1e999\" FPOGY=\"0.5\" FPOGV=\"1\" />")})
            QVERIFY2(parseOpenGazeRecord(bad).kind == OpenGazeRecord::Kind::Malformed, bad.constData());
    }

    void anOverLongLineIsNoRecord() {
        const QByteArray padding(MaxOpenGazeLineBytes, ' ');
        const OpenGazeRecord r =
            parseOpenGazeRecord("<REC FPOGX=\"0.5\" FPOGY=\"0.5\" FPOGV=\"1\"" + padding + "/>");
        QCOMPARE(r.kind, OpenGazeRecord::Kind::Malformed);
        QVERIFY(r.why.size() < 200);
    }

    void aLineWithoutEndIsBounded() {
        // A peer that never sends "\r\n": 10 MB in reads of 4 KB.
        OpenGazeLineReader reader;
        const QByteArray chunk(4096, 'x');
        qsizetype dropped = 0;
        for (int i = 0; i < 2560; ++i) {
            for (const OpenGazeLineReader::Line& line : reader.feed(chunk)) {
                QVERIFY(line.tooLong);
                ++dropped;
            }
            QVERIFY2(reader.pendingBytes() <= MaxOpenGazeLineBytes + 1,
                     qPrintable(QString::number(reader.pendingBytes())));
        }
        QCOMPARE(dropped, 1); // reported once, not per read
        // Its end ends the drop; the next record is read as usual.
        const QList<OpenGazeLineReader::Line> lines = reader.feed("xx\r\n" + rec(0.3, 0.4, 1));
        QCOMPARE(lines.size(), 1);
        QVERIFY(!lines[0].tooLong);
        QCOMPARE(parseOpenGazeRecord(lines[0].bytes).x, 0.3);
        QCOMPARE(reader.pendingBytes(), 0);
    }

    void linesAreTheSameHoweverTheReadsSplit() {
        constexpr qsizetype Max = 64;
        const QByteArray stream = rec(0.1, 0.2, 1) + "\r\n" + QByteArray(Max, 'a') + "\r\n" + // at the limit
                                  QByteArray(Max + 1, 'b') + "\n" + QByteArray(Max, 'c') + "\r\r\n" +
                                  QByteArray(3 * Max, 'd') + "\n<ACK />\r\nno end";
        auto linesOf = [&](qsizetype step) {
            OpenGazeLineReader reader(Max);
            QList<QByteArray> out;
            for (qsizetype at = 0; at < stream.size(); at += step) {
                const QByteArrayView read = QByteArrayView(stream).sliced(at, std::min(step, stream.size() - at));
                for (const OpenGazeLineReader::Line& line : reader.feed(read))
                    out << (line.tooLong ? QByteArray("<too long>") : line.bytes);
            }
            return out;
        };
        const QList<QByteArray> whole = linesOf(stream.size());
        const QList<QByteArray> expected = {"<too long>", "", QByteArray(Max, 'a'), "<too long>",
                                            "<too long>", "<too long>", "<ACK />"};
        QCOMPARE(whole, expected);
        for (const qsizetype step : {1, 2, 7, 63, 64, 65, 200})
            QCOMPARE(linesOf(step), whole);
    }

    void enablesTheStreamAndReceivesPoints() {
        FakeTracker tracker;
        QVERIFY(tracker.listen());
        auto c = client(tracker.port());
        QVERIFY(c->source->open());
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        QTRY_COMPARE_WITH_TIMEOUT(tracker.received(0), EnablePog + EnableData, Patience);
        tracker.send("<ACK ID=\"ENABLE_SEND_POG_FIX\" STATE=\"1\" />\r\n" + rec(0.1, 0.2, 1) +
                     rec(0.3, 0.4, 0) + rec(0.5, 0.6, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 3, Patience);
        QCOMPARE(c->samples[0].x, 0.1);
        QCOMPARE(c->samples[0].y, 0.2);
        QVERIFY(c->samples[0].valid);
        QVERIFY(!c->samples[1].valid);
        QCOMPARE(c->samples[2].y, 0.6);
        QVERIFY(c->samples[0].t <= c->samples[2].t);
        QVERIFY2(c->errors.isEmpty(), qPrintable(c->errors.join("; ")));
    }

    void recordsSplitAcrossReads() {
        FakeTracker tracker;
        QVERIFY(tracker.listen());
        auto c = client(tracker.port());
        QVERIFY(c->source->open());
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        QTRY_VERIFY_WITH_TIMEOUT(tracker.connections() == 1, Patience);
        const QByteArray two = rec(0.2, 0.3, 1) + rec(0.4, 0.5, 1);
        // Cut in the middle of an attribute and between \r and \n.
        const qsizetype cuts[] = {17, rec(0.2, 0.3, 1).size() - 1, two.size()};
        qsizetype from = 0;
        for (const qsizetype cut : cuts) {
            tracker.send(two.mid(from, cut - from));
            from = cut;
            QTest::qWait(30);
        }
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 2, Patience);
        QCOMPARE(c->samples[0].x, 0.2);
        QCOMPARE(c->samples[1].y, 0.5);
        QVERIFY2(c->errors.isEmpty(), qPrintable(c->errors.join("; ")));
    }

    void malformedRecordsAreReportedAndSkipped() {
        FakeTracker tracker;
        QVERIFY(tracker.listen());
        auto c = client(tracker.port());
        QVERIFY(c->source->open());
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        QTRY_VERIFY_WITH_TIMEOUT(tracker.connections() == 1, Patience);
        tracker.send("not xml at all\r\n<REC FPOGX=\"abc\" FPOGY=\"1\" FPOGV=\"1\" />\r\n"
                     "<REC FPOGX=\"0.5\" FPOGY=\"0.5\" FPOGV=\"9\" />\r\n<NACK ID=\"ENABLE_SEND_DATA\" />\r\n" +
                     rec(0.7, 0.8, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 1, Patience);
        QCOMPARE(c->samples[0].x, 0.7);
        QCOMPARE(c->errors.size(), 4);
        QVERIFY(c->errors[3].contains("refused"));
        // A line that never ends is dropped, not buffered for ever.
        tracker.send(QByteArray(70 * 1024, 'x'));
        QTRY_COMPARE_WITH_TIMEOUT(c->errors.size(), 5, Patience);
        QVERIFY2(c->errors[4].contains("longer than"), qPrintable(c->errors[4]));
        tracker.send(QByteArray(200 * 1024, 'x')); // the same line goes on: no new error
        QTest::qWait(50);
        tracker.send("\r\n" + rec(0.1, 0.1, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 2, Patience);
        QCOMPARE(c->errors.size(), 5);
        QCOMPARE(c->source->state(), GazeSource::State::Connected);
    }

    void reconnectsAfterADrop() {
        FakeTracker tracker;
        QVERIFY(tracker.listen());
        auto c = client(tracker.port());
        QVERIFY(c->source->open());
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        QTRY_VERIFY_WITH_TIMEOUT(tracker.connections() == 1, Patience);
        tracker.send(rec(0.1, 0.1, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 1, Patience);

        tracker.drop();
        QTRY_VERIFY_WITH_TIMEOUT(c->states.contains(GazeSource::State::Reconnecting), Patience);
        QTRY_VERIFY_WITH_TIMEOUT(tracker.connections() == 2, Patience);
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        // The new connection is set up like the first one, and points resume.
        QTRY_COMPARE_WITH_TIMEOUT(tracker.received(1), EnablePog + EnableData, Patience);
        tracker.send(rec(0.9, 0.9, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 2, Patience);
        QCOMPARE(c->samples[1].x, 0.9);
        QVERIFY(!c->errors.isEmpty()); // the drop was reported
    }

    void keepsTryingUntilTheTrackerListens() {
        quint16 port = 0;
        {
            QTcpServer probe; // a port nothing listens on, for now
            QVERIFY(probe.listen(QHostAddress::LocalHost));
            port = probe.serverPort();
        }
        auto c = client(port);
        QVERIFY(c->source->open()); // connecting is asynchronous: open() does not fail
        QCOMPARE(c->source->state(), GazeSource::State::Connecting);
        QTRY_VERIFY_WITH_TIMEOUT(c->errors.size() >= 2, Patience); // refused, retried, refused
        QCOMPARE(c->source->state(), GazeSource::State::Connecting);
        FakeTracker tracker;
        if (!tracker.listen(port))
            QSKIP("the probed port was taken meanwhile");
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        tracker.send(rec(0.4, 0.6, 1));
        QTRY_COMPARE_WITH_TIMEOUT(c->samples.size(), 1, Patience);
    }

    void closeStopsEverything() {
        FakeTracker tracker;
        QVERIFY(tracker.listen());
        auto c = client(tracker.port());
        QVERIFY(c->source->open());
        QTRY_COMPARE_WITH_TIMEOUT(c->source->state(), GazeSource::State::Connected, Patience);
        c->source->close();
        QCOMPARE(c->source->state(), GazeSource::State::Closed);
        const int connections = tracker.connections();
        QTest::qWait(300); // longer than a retry: none comes
        QCOMPARE(tracker.connections(), connections);
        QCOMPARE(c->source->state(), GazeSource::State::Closed);
    }
};

QTEST_GUILESS_MAIN(TestOpenGaze)
#include "tst_opengaze.moc"
