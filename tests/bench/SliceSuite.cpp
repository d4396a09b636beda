#include "SliceSuite.h"

#include "BenchCommon.h"
#include "SliceView.h"
#include "ParallelRows.h"
#include "ResliceBaseline.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QTest>
#include <cstdio>
#include <tuple>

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

// Issue 34's oblique paging: the view's plane tilted 30 degrees about the
// patient's left-right axis (sagittal: about anterior-posterior), paged one
// step along its normal through `steps` planes centred on the volume.
constexpr double ObliqueDegrees = 30;
constexpr int ObliqueSteps = 300;

Mat3 obliqueTilt(SliceOrientation o) {
    const Vec3 about = o == SliceOrientation::Sagittal ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    return rotationAbout(about, ObliqueDegrees * 3.14159265358979323846 / 180.0);
}

Vec3 centreOf(const Volume& volume) {
    const Dims d = volume.dims();
    return volume.indexToWorld({0.5 * double(d.x - 1), 0.5 * double(d.y - 1), 0.5 * double(d.z - 1)});
}

// The painted view paged along its oblique normal; ms per plane. Fails
// (empty) when the picture never changed: then nothing was drawn.
std::vector<double> pageObliquely(SliceView& view, const Volume& volume) {
    const double step = obliqueStepMm(volume.geometry());
    const Vec3 centre = centreOf(volume);
    std::vector<double> ms;
    QImage first;
    bool changed = false;
    for (int k = 0; k < ObliqueSteps; ++k) {
        QElapsedTimer timer;
        timer.start();
        view.setCrosshair(centre + (double(k - ObliqueSteps / 2) * step) * view.plane().normal);
        view.repaint();
        ms.push_back(double(timer.nsecsElapsed()) * 1e-6);
        if (k == 0)
            first = view.sliceImage().copy();
        changed = changed || view.sliceImage() != first;
    }
    return changed ? ms : std::vector<double>{};
}

// Fovea's resampling alone, or VTK's vtkImageReslice, on the same planes.
std::vector<double> resampleObliquely(const Volume& volume, SliceOrientation o, SliceInterpolation interpolation,
                                      int side, bool vtk, int vtkThreads) {
    const VolumeGeometry g = volume.geometry();
    const SliceAxes axes = sliceAxes(g.direction, o);
    const Vec3 centre = centreOf(volume);
    const SlicePlane plane = tiltedPlane(g, axes, obliqueTilt(o), indexPlane(g, axes), centre);
    const SliceViewport viewport = fitSlice(g, axes, side, side);
    const double depth = planeCoordinates(plane, centre).depth, step = obliqueStepMm(g);
    std::vector<uint8_t> grey(size_t(side) * size_t(side));
    test::ResliceBaseline baseline(volume, vtkThreads);
    std::vector<double> ms;
    for (int k = 0; k < ObliqueSteps; ++k) {
        const double at = depth + double(k - ObliqueSteps / 2) * step;
        QElapsedTimer timer;
        timer.start();
        if (vtk)
            baseline.render(plane, at, viewport, {50, 350}, interpolation, grey.data(), side, side, side);
        else
            renderObliqueSlice(volume, plane, at, viewport, {50, 350}, interpolation, grey.data(), side, side, side);
        ms.push_back(double(timer.nsecsElapsed()) * 1e-6);
    }
    return ms;
}

void printRow(const BenchRow& row) {
    std::printf("slices %s %s %s %d thr: %d planes, median %.2f ms, p95 %.2f ms (%.0f fps held), max %.2f ms\n",
                qPrintable(row.scene), qPrintable(row.renderer), qPrintable(row.variant), row.threads, row.frames, row.msMedian,
                row.msP95, 1000.0 / row.msP95, row.msMax);
}

// The oblique rows: per orientation and interpolation, the painted view,
// the resampling alone and vtkImageReslice. Paging must hold 60 fps
// (nearest) and 30 (trilinear) at the 95th percentile.
void addObliqueRows(const std::shared_ptr<const Volume>& volume, const QString& scene, int side,
                    std::vector<BenchRow>& rows, QStringList& failures) {
    for (SliceOrientation o : AllSliceOrientations)
        for (SliceInterpolation interpolation : {SliceInterpolation::Nearest, SliceInterpolation::Linear}) {
            SliceView view(o);
            view.resize(side, side);
            view.show();
            if (!QTest::qWaitForWindowExposed(&view)) {
                failures.append("slices: the slice view did not show");
                return;
            }
            view.setVolume(volume);
            view.setWindow({50, 350});
            view.setInterpolation(interpolation);
            view.setTilt(obliqueTilt(o));
            const QString variant = QStringLiteral("%1-oblique%2-%3")
                                        .arg(sliceOrientationName(o))
                                        .arg(ObliqueDegrees)
                                        .arg(interpolation == SliceInterpolation::Linear ? "linear" : "nearest");
            // Fovea's slices paint on the GUI thread, one core, leaving the
            // others to the ROI pass: VTK on one thread, and on all.
            const std::tuple<const char*, int, int> renderers[] = {{"fovea-slice-view", 0, 1},
                                                                   {"fovea-oblique-slice", 1, 1},
                                                                   {"vtk-image-reslice", 2, 1},
                                                                   {"vtk-image-reslice", 2, idealRenderThreads()}};
            for (const auto& [name, kind, threads] : renderers) {
                BenchRow row;
                row.suite = "slices";
                row.scene = scene;
                row.renderer = name;
                row.variant = variant;
                row.width = row.height = side;
                row.threads = threads;
                const std::vector<double> ms = kind == 0 ? pageObliquely(view, *volume)
                                                         : resampleObliquely(*volume, o, interpolation, side, kind == 2,
                                                                             threads);
                if (ms.empty()) {
                    failures.append(QStringLiteral("slices: paging %1 drew nothing").arg(variant));
                    continue;
                }
                setTimes(row, ms);
                printRow(row);
                const double hold = interpolation == SliceInterpolation::Linear ? 30.0 : 60.0;
                if (kind == 0 && row.msP95 > 1000.0 / hold)
                    failures.append(QStringLiteral("slices: paging %1 %2 holds %3 fps, not %4")
                                        .arg(scene, variant)
                                        .arg(1000.0 / row.msP95, 0, 'f', 0)
                                        .arg(hold));
                rows.push_back(row);
            }
        }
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
                printRow(row);
                if (painted && o == SliceOrientation::Axial && row.msP95 > 1000.0 / holdFps)
                    failures.append(QStringLiteral("slices: paging %1 %2 holds %3 fps, not %4")
                                        .arg(scene, row.variant)
                                        .arg(1000.0 / row.msP95, 0, 'f', 0)
                                        .arg(holdFps));
                rows.push_back(row);
            }
        }
    }
    addObliqueRows(volume, scene, side, rows, failures);
    return rows;
}

} // namespace fovea::bench
