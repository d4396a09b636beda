#include "SliceSuite.h"

#include "BenchCommon.h"
#include "SliceView.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QTest>
#include <cstdio>

namespace fovea::bench {
namespace {

QString variantOf(SliceOrientation o, SliceInterpolation i, const SliceSlab& slab) {
    QString v = QString::fromLatin1(sliceOrientationName(o)) + (i == SliceInterpolation::Linear ? "-linear" : "-nearest");
    if (slab.thicknessMm > 0)
        v += QStringLiteral("-slab%1mm-%2").arg(slab.thicknessMm).arg(blendName(slab.mode));
    return v;
}

// Every slice of the view's orientation, each painted at once; ms per slice.
std::vector<double> pageThrough(SliceView& view, const Volume& volume) {
    std::vector<double> ms;
    const Dims d = volume.dims();
    Vec3 ijk{0.5 * double(d.x - 1), 0.5 * double(d.y - 1), 0.5 * double(d.z - 1)};
    const int axis = view.axes().normal;
    for (int64_t k = 0; k < d[axis]; ++k) {
        ijk[axis] = double(k);
        QElapsedTimer timer;
        timer.start();
        view.setCrosshair(volume.indexToWorld(ijk));
        view.repaint();
        ms.push_back(double(timer.nsecsElapsed()) * 1e-6);
    }
    return ms;
}

std::vector<double> renderOnly(const Volume& volume, SliceOrientation o,
                               SliceInterpolation interpolation, int side, const SliceSlab& slab) {
    const SliceAxes axes = sliceAxes(volume.direction, o);
    const SliceViewport viewport = fitSlice(volume.geometry(), axes, side, side);
    std::vector<uint8_t> grey(size_t(side) * size_t(side));
    std::vector<double> ms;
    for (int64_t k = 0; k < volume.dims()[axes.normal]; ++k) {
        QElapsedTimer timer;
        timer.start();
        renderSlice(volume, axes, k, viewport, {50, 350}, interpolation, grey.data(), side, side,
                    side, slab);
        ms.push_back(double(timer.nsecsElapsed()) * 1e-6);
    }
    return ms;
}

} // namespace

std::vector<BenchRow> runSliceSuite(const QString& volumeSpec, int side, double holdFps,
                                    QStringList& failures) {
    std::vector<BenchRow> rows;
    const LoadedVolume loaded = loadVolume(volumeSpec);
    const std::shared_ptr<const Volume> volume = loaded.volume;
    const QString scene = volumeSpec.section(':', -1);
    // Thin slices both ways, and issue 33's 10 mm MIP slab.
    const std::pair<SliceInterpolation, SliceSlab> cases[] = {{SliceInterpolation::Nearest, {}},
                                                              {SliceInterpolation::Linear, {}},
                                                              {SliceInterpolation::Linear, {10, Blend::Mip}}};
    for (SliceOrientation o : AllSliceOrientations) {
        for (const auto& [interpolation, slab] : cases) {
            SliceView view(o);
            view.resize(side, side);
            view.show();
            if (!QTest::qWaitForWindowExposed(&view)) {
                failures.append("slices: the slice view did not show");
                return rows;
            }
            view.setVolume(volume);
            view.setWindow({50, 350});
            view.setInterpolation(interpolation);
            view.setSlab(slab);
            for (const bool painted : {true, false}) {
                BenchRow row;
                row.suite = "slices";
                row.scene = scene;
                row.renderer = painted ? "fovea-slice-view" : "fovea-render-slice";
                row.variant = variantOf(o, interpolation, slab);
                row.width = row.height = side;
                row.threads = 1;
                setTimes(row, painted ? pageThrough(view, *volume)
                                      : renderOnly(*volume, o, interpolation, side, slab));
                std::printf("slices %s %s %s: %d slices, median %.2f ms, p95 %.2f ms (%.0f fps "
                            "held), max %.2f ms\n",
                            qPrintable(scene), qPrintable(row.renderer), qPrintable(row.variant),
                            row.frames, row.msMedian, row.msP95, 1000.0 / row.msP95, row.msMax);
                if (painted && o == SliceOrientation::Axial && row.msP95 > 1000.0 / holdFps)
                    failures.append(QStringLiteral("slices: paging %1 %2 holds %3 fps, not %4")
                                        .arg(scene, row.variant)
                                        .arg(1000.0 / row.msP95, 0, 'f', 0)
                                        .arg(holdFps));
                rows.push_back(row);
            }
        }
    }
    return rows;
}

} // namespace fovea::bench
