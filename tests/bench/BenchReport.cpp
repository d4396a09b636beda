#include "BenchReport.h"

#include <QFile>
#include <QProcess>
#include <QTextStream>

#include <cmath>

namespace fovea::bench {
namespace {

QString num(double v) { return std::isfinite(v) ? QString::number(v, 'f', 3) : QStringLiteral("inf"); }

} // namespace

bool writeCsv(const QString& path, const std::vector<BenchRow>& rows) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Text))
        return false;
    QTextStream out(&f);
    out << "suite,scene,width,height,renderer,variant,rays_per_pixel,step_factor,threads,frames,"
           "ms_median,ms_min,ms_max,cpu_ms_median,msamples_per_s_per_core,psnr_ref,psnr_ref_roi,max_err_ref,"
           "psnr_vs_vtk,budget_mib,context_scale,roi_fraction,psnr_ref_same_rays,ms_p95\n";
    for (const BenchRow& r : rows)
        out << r.suite << ',' << r.scene << ',' << r.width << ',' << r.height << ',' << r.renderer << ','
            << r.variant << ',' << r.raysPerPixel << ',' << r.stepFactor << ',' << r.threads << ','
            << r.frames << ',' << num(r.msMedian) << ',' << num(r.msMin) << ',' << num(r.msMax) << ',' << num(r.cpuMsMedian) << ','
            << num(r.msamplesPerSecondPerCore) << ',' << num(r.psnrRef) << ',' << num(r.psnrRefRoi)
            << ',' << num(r.maxErrRef) << ',' << num(r.psnrVsVtk) << ',' << num(r.budgetMiB) << ','
            << num(r.contextScale) << ',' << num(r.roiFraction) << ',' << num(r.psnrRefSameRays) << ','
            << num(r.msP95) << '\n';
    return true;
}

QString drawPlots(const QString& folder, const QStringList& only) {
    QStringList args{folder};
    for (const QString& csv : only)
        args << QStringLiteral("--only") << csv;
    QProcess script;
    script.setProcessChannelMode(QProcess::ForwardedChannels);
    script.start(QStringLiteral(FOVEA_SOURCE_DIR "/tests/bench/plots.py"), args);
    if (!script.waitForFinished(300'000) || script.exitStatus() != QProcess::NormalExit)
        return QStringLiteral("tests/bench/plots.py did not run (%1)").arg(script.errorString());
    if (script.exitCode() != 0)
        return QStringLiteral("tests/bench/plots.py failed (exit %1; it needs python3-matplotlib)").arg(script.exitCode());
    return {};
}

} // namespace fovea::bench
