// Stack geometry from slice positions: order, spacing, direction, and what is
// loaded (with which warning) for irregular stacks.
#include "DicomGeometry.h"

#include <QTest>

using namespace fovea;

namespace {

StackInput axialStack(const std::vector<double>& zs) {
    StackInput in;
    for (double z : zs)
        in.positions.push_back({-10.0, -20.0, z});
    in.rowDirection = {1, 0, 0};
    in.columnDirection = {0, 1, 0};
    in.rowSpacing = 0.5;
    in.columnSpacing = 0.75;
    in.rows = 4;
    in.columns = 3;
    return in;
}

bool hasWarning(const StackGeometry& g, const char* text) {
    for (const auto& w : g.warnings)
        if (w.find(text) != std::string::npos)
            return true;
    return false;
}

} // namespace

class TestDicomGeometry : public QObject {
    Q_OBJECT
  private slots:
    void sortsAlongNormalAndTakesSpacingFromPositions() {
        const StackGeometry g = computeStackGeometry(axialStack({4.0, 0.0, 6.0, 2.0}));
        QCOMPARE(g.dims, (Dims{3, 4, 4}));
        QCOMPARE(g.spacing.x, 0.75); // PixelSpacing[1] is the column spacing (along x)
        QCOMPARE(g.spacing.y, 0.5);
        QCOMPARE(g.spacing.z, 2.0);
        QCOMPARE(g.origin.z, 0.0);
        QCOMPARE(g.slices[0].frame, 1);
        QCOMPARE(g.slices[3].frame, 2);
        QVERIFY(g.warnings.empty());
    }

    void directionColumnsAreRowColumnNormal() {
        StackInput in = axialStack({0, 1, 2});
        in.rowDirection = {0, 1, 0};
        in.columnDirection = {0, 0, -1}; // sagittal
        for (size_t i = 0; i < 3; ++i)
            in.positions[i] = {double(i), 0, 0};
        const StackGeometry g = computeStackGeometry(in);
        QCOMPARE(g.direction.column(0), (Vec3{0, 1, 0}));
        QCOMPARE(g.direction.column(1), (Vec3{0, 0, -1}));
        QCOMPARE(g.direction.column(2), (Vec3{-1, 0, 0}));
        QCOMPARE(g.origin.x, 2.0); // first along the normal (-x)
    }

    void missingSlicesAreInterpolated() {
        const StackGeometry g = computeStackGeometry(axialStack({0, 1, 2, 4, 5, 8}));
        QCOMPARE(g.dims.z, int64_t(9));
        QCOMPARE(g.spacing.z, 1.0);
        QCOMPARE(g.slices[3].frame, -1);
        QCOMPARE(g.slices[3].below, 2);
        QCOMPARE(g.slices[3].above, 4);
        QCOMPARE(g.slices[3].weight, 0.5);
        QCOMPARE(g.slices[7].weight, 2.0 / 3.0);
        QVERIFY(hasWarning(g, "3 slice(s) missing (largest gap 3 mm"));
    }

    void irregularSpacingLoadsLongestUniformRun() {
        const StackGeometry g = computeStackGeometry(axialStack({0, 1, 2, 3, 4.4, 5.9, 7.7}));
        QCOMPARE(g.dims.z, int64_t(4));
        QCOMPARE(g.spacing.z, 1.0);
        QVERIFY(hasWarning(g, "non-uniform slice spacing"));
        QVERIFY(hasWarning(g, "4 of 7 slices"));
    }

    void duplicatesKeepFirstInInputOrder() {
        const StackGeometry g = computeStackGeometry(axialStack({0, 1, 1, 2}));
        QCOMPARE(g.dims.z, int64_t(3));
        QCOMPARE(g.slices[1].frame, 1);
        QVERIFY(hasWarning(g, "1 slice(s) duplicate"));
    }

    void gantryTiltIsReported() {
        StackInput in = axialStack({0, 1, 2, 3});
        for (size_t i = 0; i < 4; ++i)
            in.positions[i].y += 0.2 * double(i); // ~11.3 degrees
        const StackGeometry g = computeStackGeometry(in);
        QVERIFY(hasWarning(g, "gantry tilt of 11.31 degrees"));
        QCOMPARE(g.spacing.z, 1.0); // along the normal
    }

    void singleSliceUsesThickness() {
        StackInput in = axialStack({5});
        in.sliceThickness = 3;
        const StackGeometry g = computeStackGeometry(in);
        QCOMPARE(g.dims.z, int64_t(1));
        QCOMPARE(g.spacing.z, 3.0);
        QVERIFY(hasWarning(g, "single slice"));
    }

    void emptyStackIsAnError() {
        QVERIFY_THROWS_EXCEPTION(InputError, computeStackGeometry(axialStack({})));
    }
};

QTEST_GUILESS_MAIN(TestDicomGeometry)
#include "tst_dicomgeometry.moc"
