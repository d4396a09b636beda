#include "ClassificationTable.h"
#include "OpacityCorrection.h"
#include "TransferFunction.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTest>

#include <cmath>

using namespace fovea;

class TestTransferFunction : public QObject {
    Q_OBJECT
  private slots:
    void piecewiseLinearAndClamped() {
        const TransferFunction tf({{100, 0.5}, {0, 0.0}}, {{0, {0, 0, 0}}, {100, {1, 0.5, 0}}});
        QCOMPARE(tf.opacityAt(-50), 0.0);
        QCOMPARE(tf.opacityAt(50), 0.25);
        QCOMPARE(tf.opacityAt(1000), 0.5);
        QCOMPARE(tf.colorAt(25), (Rgb{0.25, 0.125, 0}));
    }

    void windowLevelIsAGreyRamp() {
        const auto tf = TransferFunction::fromWindowLevel({50, 350});
        QCOMPARE(tf.opacityAt(-125), 0.0);
        QCOMPARE(tf.opacityAt(50), 0.5);
        QCOMPARE(tf.opacityAt(225), 1.0);
        QCOMPARE(tf.colorAt(50), (Rgb{0.5, 0.5, 0.5}));
    }

    void jsonRoundTrip() {
        const auto window = TransferFunction::fromWindowLevel({40, 400});
        QString error;
        QCOMPARE(TransferFunction::fromJson(window.toJson(), &error), std::optional(window));
        const TransferFunction points({{-100, 0}, {300, 0.8}}, {{-100, {1, 0, 0}}, {300, {1, 1, 1}}});
        QCOMPARE(TransferFunction::fromJson(points.toJson(), &error), std::optional(points));
    }

    void malformedJsonIsRejected_data() {
        QTest::addColumn<QByteArray>("json");
        QTest::newRow("not object") << QByteArray("[1]");
        QTest::newRow("no arrays") << QByteArray(R"({"x": 1})");
        QTest::newRow("opacity > 1") << QByteArray(R"({"opacity": [[0, 2]], "color": [[0, 1, 1, 1]]})");
        QTest::newRow("short colour") << QByteArray(R"({"opacity": [[0, 1]], "color": [[0, 1]]})");
        QTest::newRow("empty") << QByteArray(R"({"opacity": [], "color": []})");
        QTest::newRow("zero width") << QByteArray(R"({"window": {"level": 1, "width": 0}})");
        QTest::newRow("string level") << QByteArray(R"({"window": {"level": "a", "width": 5}})");
    }
    void malformedJsonIsRejected() {
        QFETCH(QByteArray, json);
        const QJsonDocument doc = QJsonDocument::fromJson(json);
        const QJsonValue value = doc.isObject() ? QJsonValue(doc.object()) : QJsonValue(doc.array());
        QString error;
        QVERIFY(!TransferFunction::fromJson(value, &error));
        QVERIFY(!error.isEmpty());
    }

    void tableInterpolatesOverStoredValues() {
        const auto tf = TransferFunction::fromWindowLevel({50, 350});
        // stored = (HU - 1000) / 2: the table speaks stored values, the TF HU.
        const ClassificationTable table(tf, {2.0, 1000.0}, -600, -300);
        QCOMPARE(table.storedMin(), -600);
        QCOMPARE(table.size(), 301);
        const float expected = float(tf.opacityAt(2.0 * -450 + 1000));
        QCOMPARE(table.entries()[150].opacity, expected);
        QVERIFY(!table.anyVisible(-600, -563)); // HU up to -126
        QVERIFY(table.anyVisible(-600, -562));  // HU -124
    }

    // 1 - (1 - a)^r against long-double pow, over the whole range.
    void opacityCorrectionIsStable() {
        for (double a : {1e-12, 1e-8, 1e-4, 0.01, 0.3, 0.5, 0.9, 0.999, 1 - 1e-9}) {
            for (double r : {1e-4, 1e-2, 0.5, 1.0, 3.0, 100.0, 1e4}) {
                const double got = correctedOpacity(a, r);
                const long double want = 1.0L - std::pow(1.0L - static_cast<long double>(a), static_cast<long double>(r));
                const double tol = 1e-12 * double(want) + 1e-300;
                QVERIFY2(std::abs(double(want) - got) <= tol * 10 || std::abs(double(want) - got) < 1e-15,
                         qPrintable(QString("a=%1 r=%2 got %3 want %4").arg(a).arg(r).arg(got).arg(double(want))));
                QVERIFY(got >= 0 && got <= 1);
            }
        }
        QCOMPARE(correctedOpacity(0.0, 5.0), 0.0);
        QCOMPARE(correctedOpacity(1.0, 1e-4), 1.0);
        // Step-size invariance: n steps of r/n compose to one step of r.
        const double a = 0.2, r = 2.0;
        for (int n : {1, 2, 8, 1000}) {
            double transmittance = 1;
            for (int i = 0; i < n; ++i)
                transmittance *= 1 - correctedOpacity(a, r / n);
            QVERIFY(std::abs((1 - transmittance) - correctedOpacity(a, r)) < 1e-13);
        }
    }
};

QTEST_GUILESS_MAIN(TestTransferFunction)
#include "tst_transferfunction.moc"
