#include "VolumeChecks.h"

#include <QTest>
#include <cmath>
#include <limits>

using namespace fovea;

Q_DECLARE_METATYPE(fovea::Vec3)

namespace {

Volume smallVolume() {
    Volume v({4, 3, 2});
    v.spacing = {0.5, 0.75, 2.0};
    v.origin = {-10, 20, 5};
    return v;
}

// The rule's message, or "" when the volume passed.
QString refusal(Volume& v) {
    std::vector<std::string> warnings;
    try {
        checkVolumeGeometry(v, warnings);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

void setColumn(Mat3& m, int c, Vec3 v) {
    for (int r = 0; r < 3; ++r)
        m.m[r][c] = v[r];
}

} // namespace

class TestVolumeChecks : public QObject {
    Q_OBJECT
  private slots:
    void plainVolumePassesUnchanged() {
        Volume v = smallVolume();
        v.direction.m[0][0] = 0;
        v.direction.m[1][0] = 1;
        v.direction.m[0][1] = -1;
        v.direction.m[1][1] = 0;
        const Mat3 before = v.direction;
        std::vector<std::string> warnings;
        checkVolumeGeometry(v, warnings);
        QVERIFY(warnings.empty());
        QCOMPARE(v.direction, before);
        QCOMPARE(v.spacing, (Vec3{0.5, 0.75, 2.0}));
    }

    void negativeSpacingIsFlippedWithAWarning() {
        Volume v = smallVolume();
        v.spacing.y = -0.75;
        std::vector<std::string> warnings;
        checkVolumeGeometry(v, warnings);
        QCOMPARE(warnings.size(), size_t(1));
        QCOMPARE(v.spacing, (Vec3{0.5, 0.75, 2.0}));
        QCOMPARE(v.direction.column(1), (Vec3{0, -1, 0}));
        QCOMPARE(v.direction.column(0), (Vec3{1, 0, 0}));
    }

    void badSpacingIsRefused_data() {
        QTest::addColumn<double>("spacing");
        QTest::newRow("zero") << 0.0;
        QTest::newRow("nan") << std::numeric_limits<double>::quiet_NaN();
        QTest::newRow("inf") << std::numeric_limits<double>::infinity();
        QTest::newRow("-inf") << -std::numeric_limits<double>::infinity();
        QTest::newRow("tiny") << 1e-9;
        QTest::newRow("huge") << 1e9;
        QTest::newRow("huge negative") << -1e9;
    }
    void badSpacingIsRefused() {
        QFETCH(double, spacing);
        Volume v = smallVolume();
        v.spacing.z = spacing;
        const QString message = refusal(v);
        QVERIFY2(message.contains("spacing along k"), qPrintable(message));
    }

    void badDirectionIsRefused_data() {
        QTest::addColumn<Vec3>("column1");
        QTest::newRow("singular") << Vec3{1, 0, 0};
        QTest::newRow("zero column") << Vec3{0, 0, 0};
        QTest::newRow("sheared") << Vec3{0.5, 1, 0};
        QTest::newRow("scaled") << Vec3{0, 2, 0};
        QTest::newRow("nan") << Vec3{0, std::nan(""), 0};
        QTest::newRow("inf") << Vec3{0, std::numeric_limits<double>::infinity(), 0};
    }
    void badDirectionIsRefused() {
        QFETCH(Vec3, column1);
        Volume v = smallVolume();
        setColumn(v.direction, 1, column1);
        const QString message = refusal(v);
        QVERIFY2(message.contains("direction matrix"), qPrintable(message));
    }

    void nearlyOrthonormalDirectionIsRepaired() {
        Volume v = smallVolume();
        setColumn(v.direction, 0, {1, 2e-4, 0});
        setColumn(v.direction, 1, {0, 1.0003, 1e-4});
        std::vector<std::string> warnings;
        checkVolumeGeometry(v, warnings);
        QVERIFY(warnings.empty());
        for (int c = 0; c < 3; ++c) {
            QVERIFY(std::abs(norm(v.direction.column(c)) - 1) < 1e-12);
            for (int o = c + 1; o < 3; ++o)
                QVERIFY(std::abs(dot(v.direction.column(c), v.direction.column(o))) < 1e-12);
        }
        // Still right-handed, and still close to what the file said.
        QVERIFY(dot(cross(v.direction.column(0), v.direction.column(1)), v.direction.column(2)) >
                0.99);
        QVERIFY(std::abs(v.direction.m[1][0] - 2e-4) < 1e-9);
    }

    void originAndExtentAreBounded() {
        Volume far = smallVolume();
        far.origin.x = 1e200;
        QVERIFY(refusal(far).contains("origin"));
        Volume nan = smallVolume();
        nan.origin.y = std::nan("");
        QVERIFY(refusal(nan).contains("origin"));
        // Origin and spacing each in bounds, but the far corner is not.
        Volume wide({2000, 2, 2});
        wide.origin = {9e6, 0, 0};
        wide.spacing = {1000, 1, 1};
        QVERIFY(refusal(wide).contains("reaches"));
        Volume edge({2, 2, 2});
        edge.origin = {-MaxCoordinateMm, 0, 0};
        QVERIFY(refusal(edge).isEmpty());
    }

    void valueMapMustBeFinite_data() {
        QTest::addColumn<double>("scale");
        QTest::addColumn<double>("offset");
        QTest::newRow("zero scale") << 0.0 << 0.0;
        QTest::newRow("nan scale") << std::nan("") << 0.0;
        QTest::newRow("inf offset") << 1.0 << std::numeric_limits<double>::infinity();
        QTest::newRow("overflows at 32767") << 1e303 << 1.7e308;
        QTest::newRow("overflows at -32768") << 1e303 << -1.7e308;
    }
    void valueMapMustBeFinite() {
        QFETCH(double, scale);
        QFETCH(double, offset);
        Volume v = smallVolume();
        v.valueMap = {scale, offset};
        QVERIFY(refusal(v).contains("value map"));
    }

    void emptyVolumeIsRefused() {
        Volume v;
        QVERIFY(refusal(v).contains("no voxels"));
    }
};

QTEST_GUILESS_MAIN(TestVolumeChecks)
#include "tst_volumechecks.moc"
