// Misbehaving PACS peers (issue 38, labels pacs and faults), each a real
// socket on 127.0.0.1: a listener that never answers, an SCP built on
// DCMTK's own DcmSCP that accepts the association and then stalls, and
// one that answers a C-FIND with hostile datasets. Each ends in a
// plain-words error within its timeout, or in records that hold only what
// was sent, never in a hang or a crash.
#include "PacsClient.h"

#include <QElapsedTimer>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTest>
#include <atomic>
#include <chrono>
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/scp.h>
#include <functional>
#include <thread>

using namespace fovea;

namespace {

uint16_t freePort() {
    QTcpServer server;
    return server.listen(QHostAddress::LocalHost, 0) ? uint16_t(server.serverPort()) : 0;
}

// A DcmSCP on its own thread that answers C-FIND with `answers` (each a
// pending response), or, when `stall` is set, never answers anything.
class HostileScp : public DcmSCP {
  public:
    HostileScp(uint16_t port, bool stall, std::vector<DcmDataset> answers)
        : m_stall(stall), m_answers(std::move(answers)) {
        setAETitle("HOSTILE");
        setPort(port);
        setConnectionBlockingMode(DUL_NOBLOCK);
        setConnectionTimeout(1);
        OFList<OFString> syntaxes;
        syntaxes.push_back(UID_LittleEndianExplicitTransferSyntax);
        syntaxes.push_back(UID_LittleEndianImplicitTransferSyntax);
        addPresentationContext(UID_FINDStudyRootQueryRetrieveInformationModel, syntaxes);
        addPresentationContext(UID_FINDPatientRootQueryRetrieveInformationModel, syntaxes);
    }
    ~HostileScp() override { stopAndJoin(); }

    bool start() {
        if (openListenPort().bad())
            return false;
        m_thread = std::thread([this] { acceptAssociations(); });
        return true;
    }
    void stopAndJoin() {
        m_stop = true;
        if (m_thread.joinable())
            m_thread.join();
    }

  protected:
    OFBool stopAfterConnectionTimeout() override { return m_stop.load(); }
    OFBool stopAfterCurrentAssociation() override { return m_stop.load(); }

    OFCondition handleIncomingCommand(T_DIMSE_Message* message,
                                      const DcmPresentationContextInfo& info) override {
        if (m_stall) { // the association stays open; no answer comes
            while (!m_stop.load())
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            return DIMSE_NOVALIDPRESENTATIONCONTEXTID;
        }
        if (message->CommandField != DIMSE_C_FIND_RQ)
            return DcmSCP::handleIncomingCommand(message, info);
        DcmDataset* query = nullptr;
        T_DIMSE_C_FindRQ& request = message->msg.CFindRQ;
        OFCondition c = receiveFINDRequest(request, info.presentationContextID, query);
        delete query;
        for (DcmDataset& answer : m_answers) {
            DcmDataset copy(answer);
            copy.putAndInsertString(DCM_QueryRetrieveLevel, "STUDY");
            if (c.good())
                c = sendFINDResponse(info.presentationContextID, request.MessageID,
                                     request.AffectedSOPClassUID, &copy,
                                     STATUS_FIND_Pending_MatchesAreContinuing, nullptr);
        }
        if (c.good())
            c = sendFINDResponse(info.presentationContextID, request.MessageID,
                                 request.AffectedSOPClassUID, nullptr, STATUS_Success, nullptr);
        if (c.bad())
            qWarning("the hostile SCP's C-FIND: %s", c.text());
        return c;
    }

  private:
    bool m_stall;
    std::vector<DcmDataset> m_answers;
    std::atomic<bool> m_stop{false};
    std::thread m_thread;
};

PacsNode hostileNode(uint16_t port) {
    return *parsePacsNode("HOSTILE@127.0.0.1:" + std::to_string(port));
}

// `call` throws PacsError within `limitMs`; its message is returned.
QString errorWithin(const std::function<void()>& call, qint64 limitMs) {
    QElapsedTimer t;
    t.start();
    try {
        call();
    } catch (const PacsError& e) {
        if (t.elapsed() > limitMs)
            return QString("too late (%1 ms): %2").arg(t.elapsed()).arg(e.what());
        return QString::fromUtf8(e.what());
    }
    return "no error";
}

} // namespace

class TestHostilePeers : public QObject {
    Q_OBJECT
    PacsSettings m_settings;

  private slots:
    void initTestCase() {
        m_settings.connectTimeoutSeconds = 2;
        m_settings.dimseTimeoutSeconds = 2;
    }

    // A port that accepts the TCP connection and never says a word: the
    // association request times out.
    void aSilentListenerTimesOut() {
        QTcpServer silent;
        QVERIFY(silent.listen(QHostAddress::LocalHost, 0));
        std::atomic<bool> done{false};
        std::thread client([&] {
            const QString why = errorWithin(
                [&] { echo(hostileNode(uint16_t(silent.serverPort())), m_settings); }, 15000);
            QVERIFY2(why.startsWith("cannot reach") || why.contains("C-ECHO"), qPrintable(why));
            done = true;
        });
        while (!done) // the accepts happen on this thread's event loop
            QTest::qWait(20);
        client.join();
    }

    // A DCMTK SCP that accepts the association and then never answers: the
    // C-FIND's DIMSE timeout ends it, in words.
    void anScpThatStallsTimesOut() {
        const uint16_t port = freePort();
        HostileScp scp(port, true, {});
        QVERIFY(scp.start());
        const QString why =
            errorWithin([&] { find(hostileNode(port), m_settings, QueryLevel::Study, {}); }, 15000);
        QVERIFY2(why.contains("C-FIND") && !why.startsWith("too late") && why != "no error",
                 qPrintable(why));
        scp.stopAndJoin();
    }

    // C-FIND answers of hostile shape: a 60 KiB name, a date that is no
    // date, keys missing, an unknown private element, a value with control
    // bytes. The records hold what was sent, as text, and nothing else.
    void hostileFindAnswersAreReadAsText() {
        std::vector<DcmDataset> answers(3);
        answers[0].putAndInsertString(DCM_PatientName, std::string(60000, 'A').c_str());
        answers[0].putAndInsertString(DCM_StudyDate, "not a date");
        answers[0].putAndInsertString(DCM_StudyInstanceUID, "1.2.3");
        answers[1].putAndInsertString(DCM_StudyDescription, "tab\there\x01\x7f");
        answers[1].putAndInsertString(DcmTag(0x0009, 0x0010, EVR_LO), "PRIVATE CREATOR");
        // answers[2] is empty: every key missing
        const uint16_t port = freePort();
        HostileScp scp(port, false, std::move(answers));
        QVERIFY(scp.start());
        std::vector<DicomRecord> records;
        try {
            records = find(hostileNode(port), m_settings, QueryLevel::Study, {});
        } catch (const PacsError& e) {
            QFAIL(e.what());
        }
        QCOMPARE(records.size(), size_t(3));
        QCOMPARE(records[0].at("PatientName").size(), size_t(60000));
        QCOMPARE(records[0].at("StudyDate"), std::string("not a date"));
        QCOMPARE(records[0].at("StudyInstanceUID"), std::string("1.2.3"));
        for (const DicomRecord& r : records)
            QCOMPARE(r.size(), returnKeys(QueryLevel::Study).size());
        QVERIFY(records[2].at("StudyInstanceUID").empty());
        scp.stopAndJoin();
    }
};

QTEST_GUILESS_MAIN(TestHostilePeers)
#include "tst_hostilepeers.moc"
