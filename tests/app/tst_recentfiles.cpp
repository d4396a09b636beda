// Recent files in QSettings (a temporary location): order, no duplicates, at
// most eight, the menu's actions by name, Clear, and openRequested.
#include "RecentFiles.h"

#include <QAction>
#include <QApplication>
#include <QMenu>
#include <QSettings>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

class TestRecentFiles : public QObject {
    Q_OBJECT
    QTemporaryDir m_settingsDir;

    static QAction* action(const RecentFiles& recent, const QString& name) {
        return recent.menu()->findChild<QAction*>(name);
    }

  private slots:
    void initTestCase() {
        QVERIFY(m_settingsDir.isValid());
        QCoreApplication::setOrganizationName("FoveaTests");
        QCoreApplication::setApplicationName("tst_recentfiles");
        QSettings::setDefaultFormat(QSettings::IniFormat);
        QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, m_settingsDir.path());
    }

    void init() { QSettings().remove("recentFiles"); }

    void newestFirstWithoutDuplicates() {
        RecentFiles recent;
        QVERIFY(recent.paths().isEmpty());
        recent.add("/data/a.nrrd");
        recent.add("/data/b.mha");
        recent.add("/data/a.nrrd");
        QCOMPARE(recent.paths(), QStringList({"/data/a.nrrd", "/data/b.mha"}));
        QCOMPARE(QSettings().value("recentFiles").toStringList(), recent.paths());
    }

    void keepsTheLastEight() {
        RecentFiles recent;
        for (int i = 0; i < 12; ++i)
            recent.add(QString("/data/%1.nrrd").arg(i));
        QCOMPARE(recent.paths().size(), RecentFiles::MaxCount);
        QCOMPARE(recent.paths().front(), QString("/data/11.nrrd"));
        QCOMPARE(recent.paths().back(), QString("/data/4.nrrd"));
    }

    void survivesARestart() {
        {
            RecentFiles recent;
            recent.add("phantom:tiny");
            recent.add("/data/ct");
        }
        RecentFiles again;
        QCOMPARE(again.paths(), QStringList({"/data/ct", "phantom:tiny"}));
    }

    void menuHasOneActionPerFileAndClear() {
        RecentFiles recent;
        QCOMPARE(recent.menu()->objectName(), QString("recentFilesMenu"));
        QVERIFY(action(recent, "noRecentFilesAction"));
        QVERIFY(!action(recent, "clearRecentFilesAction")->isEnabled());
        recent.add("/data/a&b.nrrd");
        recent.add("phantom:tiny");
        QVERIFY(!action(recent, "noRecentFilesAction"));
        QCOMPARE(action(recent, "recentFile0")->data().toString(), QString("phantom:tiny"));
        QCOMPARE(action(recent, "recentFile1")->data().toString(), QString("/data/a&b.nrrd"));
        QVERIFY(action(recent, "recentFile1")->text().contains("a&&b.nrrd"));
        QVERIFY(!action(recent, "recentFile2"));
        QVERIFY(action(recent, "clearRecentFilesAction")->isEnabled());
    }

    void triggeringAnActionRequestsItsFile() {
        RecentFiles recent;
        recent.add("/data/a.nrrd");
        recent.add("/data/b.nrrd");
        QSignalSpy requested(&recent, &RecentFiles::openRequested);
        // The receiver typically re-adds the path at once, rebuilding the menu
        // under the action that is still emitting.
        connect(&recent, &RecentFiles::openRequested, &recent, [&recent](const QString& p) { recent.add(p); });
        action(recent, "recentFile1")->trigger();
        QCOMPARE(requested.count(), 1);
        QCOMPARE(requested.first().first().toString(), QString("/data/a.nrrd"));
        QCOMPARE(recent.paths().front(), QString("/data/a.nrrd"));
        QCOMPARE(action(recent, "recentFile0")->data().toString(), QString("/data/a.nrrd"));
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
    }

    void clearEmptiesListAndSettings() {
        RecentFiles recent;
        recent.add("/data/a.nrrd");
        QSignalSpy changed(&recent, &RecentFiles::changed);
        action(recent, "clearRecentFilesAction")->trigger();
        QCOMPARE(changed.count(), 1);
        QVERIFY(recent.paths().isEmpty());
        QVERIFY(QSettings().value("recentFiles").toStringList().isEmpty());
        QVERIFY(!action(recent, "recentFile0"));
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
    }

    void removeDropsOnePath() {
        RecentFiles recent;
        recent.add("/data/a.nrrd");
        recent.add("/data/b.nrrd");
        recent.remove("/data/a.nrrd");
        QCOMPARE(recent.paths(), QStringList({"/data/b.nrrd"}));
    }
};

QTEST_MAIN(TestRecentFiles)
#include "tst_recentfiles.moc"
