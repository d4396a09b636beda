// The user's preset list: the built-in file's JSON form both ways, entries
// that do not parse left out and named, hostile files refused at the door
// (a FIFO does not hang, an oversized file is not read), and a change that
// cannot be written leaves the list as it was.
#include "VolumeRenderingPresets.h"

#include <QCoreApplication>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>
#include <sys/stat.h>

using namespace fovea;

namespace {

void writeFile(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    QCOMPARE(f.write(bytes), bytes.size());
}

VolumeRenderingPreset mipPreset() {
    return {"Vessels", "MR",       TransferFunction::fromWindowLevel({300, 600}),
            false,     Blend::Mip, false};
}

} // namespace

class TestUserPresets : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

  private slots:
    void theBuiltInListRoundTrips() {
        const QList<VolumeRenderingPreset> builtIn = volumeRenderingPresets();
        QVERIFY(builtIn.size() >= 8);
        QStringList skipped;
        const auto again =
            parseVolumeRenderingPresets(volumeRenderingPresetsToJson(builtIn), &skipped);
        QVERIFY2(skipped.isEmpty(), qPrintable(skipped.join("; ")));
        QCOMPARE(again.size(), builtIn.size());
        for (int i = 0; i < again.size(); ++i) {
            QCOMPARE(again[i].name, builtIn[i].name);
            QCOMPARE(again[i].tf, builtIn[i].tf);
            QCOMPARE(again[i].blend, builtIn[i].blend);
            QCOMPARE(again[i].shaded, builtIn[i].shaded);
            QCOMPARE(again[i].isDefault, builtIn[i].isDefault);
        }
    }

    void aSavedPresetIsReadBackWhole() {
        const QString file =
            m_dir.filePath("a/presets/volume-rendering.json"); // folders made on the way
        UserPresets presets(file);
        QVERIFY(presets.load().isEmpty()); // no file yet: an empty list
        QVERIFY(presets.save(mipPreset()).isEmpty());
        UserPresets reread(file);
        QVERIFY(reread.load().isEmpty());
        QCOMPARE(reread.presets().size(), 1);
        const VolumeRenderingPreset& p = reread.presets()[0];
        QCOMPARE(p.name, QString("Vessels"));
        QCOMPARE(p.modality, QString("MR"));
        QCOMPARE(p.tf, mipPreset().tf); // a window stays a window
        QVERIFY(p.tf.windowLevel());
        QCOMPARE(p.blend, Blend::Mip);
        QCOMPARE(p.shaded, std::optional(false));
        // Same name: replaced, not doubled; rename and remove.
        VolumeRenderingPreset lit = mipPreset();
        lit.shaded = true;
        QVERIFY(reread.save(lit).isEmpty());
        QCOMPARE(reread.presets().size(), 1);
        QVERIFY(
            reread.save({"Other", {}, TransferFunction(), false, Blend::Composite, {}}).isEmpty());
        QVERIFY(reread.rename("Vessels", "Other").contains("exists already"));
        QVERIFY(reread.rename("Nope", "X").contains("no preset"));
        QVERIFY(reread.rename("Vessels", " Arteries ").isEmpty());
        QCOMPARE(reread.indexOf("Arteries"), 0);
        QVERIFY(reread.remove("Other").isEmpty());
        UserPresets third(file);
        QVERIFY(third.load().isEmpty());
        QCOMPARE(third.presets().size(), 1);
        QCOMPARE(third.presets()[0].name, QString("Arteries"));
        QCOMPARE(third.presets()[0].shaded, std::optional(true));
    }

    void badEntriesAreLeftOutAndNamed() {
        const QString file = m_dir.filePath("mixed.json");
        QJsonArray list = volumeRenderingPresetsToJson({mipPreset()});
        list.append(QJsonObject{{"name", "Bad blend"},
                                {"blend", "xray"},
                                {"window", QJsonObject{{"level", 0}, {"width", 1}}}});
        list.append(QJsonObject{{"name", "No points"}});
        list.append(QJsonObject{{"opacity", QJsonArray{}}});
        list.append(42);
        list.append(QJsonObject{{"name", "Bad shading"},
                                {"shading", "yes"},
                                {"window", QJsonObject{{"level", 0}, {"width", 1}}}});
        writeFile(file, QJsonDocument(list).toJson());
        UserPresets target(m_dir.filePath("target.json"));
        int imported = 0;
        QStringList skipped;
        QVERIFY(target.importFrom(file, &imported, &skipped).isEmpty());
        QCOMPARE(imported, 1);
        QCOMPARE(skipped.size(), 5);
        QVERIFY(skipped[0].startsWith("'Bad blend': \"blend\" must be"));
        QVERIFY(skipped[2].startsWith("entry 4: a preset needs a \"name\""));
        QVERIFY(skipped[3].startsWith("entry 5: not an object"));
        QVERIFY(skipped[4].contains("\"shading\" must be true or false"));
    }

    void hostileFilesAreRefused() {
        UserPresets target(m_dir.filePath("hostile-target.json"));
        QVERIFY(target.save(mipPreset()).isEmpty());
        int imported = 0;
        QStringList skipped;
        const QString fifo = m_dir.filePath("fifo.json");
        QCOMPARE(mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        QVERIFY(target.importFrom(fifo, &imported, &skipped)
                    .contains("not a regular file")); // and no hang
        const QString big = m_dir.filePath("big.json");
        writeFile(big, QByteArray(UserPresets::MaxFileBytes + 1, ' '));
        QVERIFY(target.importFrom(big, &imported, &skipped).contains("at most 4 MiB"));
        const QString many = m_dir.filePath("many.json");
        QJsonArray list;
        for (int i = 0; i <= UserPresets::MaxPresets; ++i)
            list.append(QJsonObject{{"name", QString::number(i)}});
        writeFile(many, QJsonDocument(list).toJson(QJsonDocument::Compact));
        QVERIFY(target.importFrom(many, &imported, &skipped).contains("at most 1000"));
        const QString notJson = m_dir.filePath("truncated.json");
        writeFile(notJson,
                  QJsonDocument(volumeRenderingPresetsToJson({mipPreset()})).toJson().chopped(5));
        QVERIFY(target.importFrom(notJson, &imported, &skipped).contains("is not JSON"));
        QVERIFY(target.importFrom(m_dir.filePath("absent.json"), &imported, &skipped)
                    .contains("cannot be opened"));
        QCOMPARE(target.presets().size(), 1); // nothing changed
        QCOMPARE(imported, 0);
    }

    // A save killed mid-write leaves "<list>.<pid>.part": the next start
    // removes it (its process is gone) and never reads it; a live writer's
    // part (this process's own) stays.
    void aKilledSavesPartFileIsRemovedAtTheNextStart() {
        const QString file = m_dir.filePath("killed/volume-rendering.json");
        UserPresets presets(file);
        QVERIFY(presets.save(mipPreset()).isEmpty());
        const QString dead =
            file + QStringLiteral(".2147483646.part"); // above any pid_max: no such process
        const QString live =
            file + QStringLiteral(".%1.part").arg(QCoreApplication::applicationPid());
        writeFile(dead, "[{\"name\": \"half");
        writeFile(live, "[");
        UserPresets reread(file);
        QVERIFY(reread.load().isEmpty());
        QCOMPARE(reread.presets().size(), 1);
        QVERIFY(!QFile::exists(dead));
        QVERIFY(QFile::exists(live));
    }

    // A list that cannot be written (its path is a folder) is not changed in
    // memory either, and the file it was read from is never half-written.
    void aFailedWriteChangesNothing() {
        const QString file = m_dir.filePath("kept.json");
        UserPresets presets(file);
        QVERIFY(presets.save(mipPreset()).isEmpty());
        const QByteArray before = [&] {
            QFile f(file);
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        }();
        QVERIFY(QDir().mkpath(m_dir.filePath("folder.json")));
        UserPresets blocked(m_dir.filePath("folder.json"));
        QVERIFY(!blocked.load().isEmpty());
        QVERIFY(!blocked.save(mipPreset()).isEmpty());
        QVERIFY(blocked.presets().isEmpty());
        QVERIFY(!presets.exportTo(m_dir.filePath("folder.json")).isEmpty());
        QFile f(file);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), before);
    }
};

QTEST_GUILESS_MAIN(TestUserPresets)
#include "tst_userpresets.moc"
