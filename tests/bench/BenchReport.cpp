#include "BenchReport.h"

#include <QFile>
#include <QImage>
#include <QPainter>
#include <QTextStream>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

namespace fovea::bench {
namespace {

QString num(double v) { return std::isfinite(v) ? QString::number(v, 'f', 3) : QStringLiteral("inf"); }

const QColor Palette[] = {QColor(61, 126, 166), QColor(230, 126, 34), QColor(46, 160, 67),
                          QColor(155, 89, 182), QColor(200, 60, 60), QColor(120, 120, 120)};

// The frame of a line plot: title, box, axis labels and five ticks a side.
struct PlotArea {
    int left = 70, top = 50, w = 600, h = 330;
};
void drawAxes(QPainter& p, int imageWidth, const PlotArea& a, const QString& title, const QString& xLabel,
              const QString& yLabel, const std::function<QString(int)>& xTick,
              const std::function<QString(int)>& yTick) {
    p.drawText(QRect(0, 8, imageWidth, 24), Qt::AlignHCenter, title);
    p.drawRect(a.left, a.top, a.w, a.h);
    p.drawText(QRect(a.left, a.top + a.h + 20, a.w, 20), Qt::AlignHCenter, xLabel);
    p.drawText(QRect(0, a.top - 30, a.left + 120, 20), Qt::AlignLeft, yLabel);
    for (int t = 0; t <= 4; ++t) {
        p.drawText(QRect(a.left + t * a.w / 4 - 30, a.top + a.h + 2, 60, 16), Qt::AlignHCenter, xTick(t));
        p.drawText(QRect(0, a.top + a.h - t * a.h / 4 - 8, a.left - 6, 16), Qt::AlignRight, yTick(t));
    }
}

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

bool writeTimingPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows) {
    std::map<QString, std::vector<const BenchRow*>> groups;
    QStringList series;
    for (const BenchRow& r : rows) {
        groups[QStringLiteral("%1 %2x%3").arg(r.scene).arg(r.width).arg(r.height)].push_back(&r);
        const QString s = r.renderer + " " + r.variant;
        if (!series.contains(s))
            series.append(s);
    }
    const int barW = 28, groupGap = 40, left = 70, top = 50, plotH = 320;
    const int groupW = int(series.size()) * barW;
    const int width = left + int(groups.size()) * (groupW + groupGap) + 260;
    QImage img(std::max(width, 640), top + plotH + 90, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    double maxMs = 1;
    for (const BenchRow& r : rows)
        maxMs = std::max(maxMs, r.msMedian);
    p.drawText(QRect(0, 8, img.width(), 24), Qt::AlignHCenter, title);
    p.drawLine(left, top, left, top + plotH);
    p.drawLine(left, top + plotH, img.width() - 250, top + plotH);
    for (int t = 0; t <= 4; ++t) {
        const int y = top + plotH - t * plotH / 4;
        p.drawText(QRect(0, y - 8, left - 6, 16), Qt::AlignRight, QString::number(maxMs * t / 4, 'f', 0));
    }
    p.save();
    p.translate(14, top + plotH / 2);
    p.rotate(-90);
    p.drawText(QRect(-60, -10, 120, 20), Qt::AlignCenter, "median ms");
    p.restore();
    int gx = left + groupGap / 2;
    for (const auto& [name, members] : groups) {
        for (const BenchRow* r : members) {
            const int s = int(series.indexOf(r->renderer + " " + r->variant));
            const int h = int(r->msMedian / maxMs * plotH);
            const QRect bar(gx + s * barW, top + plotH - h, barW - 4, h);
            p.fillRect(bar, Palette[s % 6]);
            p.save();
            p.translate(bar.center().x() + 4, bar.top() - 4);
            p.rotate(-90);
            p.setFont(QFont(p.font().family(), 7));
            p.drawText(0, 0, QStringLiteral("%1 dB").arg(r->psnrRef, 0, 'f', 1));
            p.restore();
        }
        p.drawText(QRect(gx - 10, top + plotH + 6, groupW + 20, 40), Qt::AlignHCenter | Qt::TextWordWrap, name);
        gx += groupW + groupGap;
    }
    for (int s = 0; s < series.size(); ++s) {
        const int y = top + 10 + s * 20;
        p.fillRect(img.width() - 240, y, 14, 14, Palette[s % 6]);
        p.drawText(img.width() - 220, y + 12, series[s]);
    }
    return img.save(path, "PNG");
}

bool writeQualityPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows) {
    QImage img(720, 460, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const int left = 70, top = 50, w = 600, h = 330;
    // Milliseconds on a log axis: the settings span two orders of magnitude.
    double minMs = 1e300, maxMs = 0, minDb = 1e9, maxDb = -1e9;
    // The oversampling suite renders only its ROI in one variant, so its error is the ROI's.
    auto dbOf = [](const BenchRow& r) { return r.suite == "oversampling" ? r.psnrRefRoi : r.psnrRef; };
    for (const BenchRow& r : rows) {
        if (r.msMedian > 0) {
            minMs = std::min(minMs, r.msMedian);
            maxMs = std::max(maxMs, r.msMedian);
        }
        if (std::isfinite(dbOf(r))) {
            minDb = std::min(minDb, dbOf(r));
            maxDb = std::max(maxDb, dbOf(r));
        }
    }
    if (minDb > maxDb || !(maxMs > 0))
        return false;
    minMs /= 1.2;
    maxMs = std::max(maxMs * 1.2, minMs * 2);
    auto xOf = [&](double ms) { return left + std::log(std::max(ms, minMs) / minMs) / std::log(maxMs / minMs) * w; };
    minDb = std::floor(minDb - 1);
    maxDb = std::ceil(maxDb + 1);
    p.drawText(QRect(0, 8, img.width(), 24), Qt::AlignHCenter, title);
    p.drawRect(left, top, w, h);
    p.drawText(QRect(left, top + h + 20, w, 20), Qt::AlignHCenter, "median ms per frame (log)");
    p.drawText(QRect(0, top - 30, left + 40, 20), Qt::AlignLeft, "PSNR dB");
    for (int t = 0; t <= 4; ++t) {
        const double ms = minMs * std::pow(maxMs / minMs, t / 4.0);
        p.drawText(QRect(int(xOf(ms)) - 30, top + h + 2, 60, 16), Qt::AlignHCenter, QString::number(ms, 'f', ms < 10 ? 1 : 0));
        p.drawText(QRect(0, top + h - t * h / 4 - 8, left - 6, 16), Qt::AlignRight,
                   QString::number(minDb + (maxDb - minDb) * t / 4, 'f', 1));
    }
    // One line per scene, variant and rays per pixel through its step
    // factors; where every such line has one point (no step factors swept),
    // one line per scene and variant through its rays per pixel.
    auto series = [&](bool byRays) {
        std::map<QString, std::vector<const BenchRow*>> lines;
        for (const BenchRow& r : rows)
            if (std::isfinite(dbOf(r)))
                lines[r.scene + ' ' + r.variant + (byRays ? QStringLiteral(" %1 rpp").arg(r.raysPerPixel) : QString())]
                    .push_back(&r);
        return lines;
    };
    auto lines = series(true);
    const bool stepLines = std::any_of(lines.begin(), lines.end(), [](const auto& l) { return l.second.size() > 1; });
    if (!stepLines)
        lines = series(false);
    auto at = [&](const BenchRow* r) {
        return QPointF(xOf(r->msMedian), top + h - (dbOf(*r) - minDb) / (maxDb - minDb) * h);
    };
    int i = 0;
    for (auto& [name, points] : lines) {
        std::sort(points.begin(), points.end(), [](const BenchRow* a, const BenchRow* b) { return a->msMedian < b->msMedian; });
        const QColor colour = Palette[i++ % 6];
        p.setPen(QPen(colour, 2));
        for (size_t k = 1; k < points.size(); ++k)
            p.drawLine(at(points[k - 1]), at(points[k]));
        p.setPen(Qt::black);
        p.setBrush(colour);
        for (const BenchRow* r : points) {
            p.drawEllipse(at(r), 4, 4);
            p.drawText(at(r) + QPointF(6, 14),
                       stepLines ? QStringLiteral("f%1").arg(r->stepFactor) : QStringLiteral("%1").arg(r->raysPerPixel));
        }
        const QPointF end = at(points.back());
        const int labelWidth = p.fontMetrics().horizontalAdvance(name);
        p.drawText(end + QPointF(end.x() + 8 + labelWidth > img.width() ? -8 - labelWidth : 8, -6), name);
    }
    return img.save(path, "PNG");
}

} // namespace fovea::bench

namespace fovea::bench {

bool writeScalePlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows) {
    std::map<QString, std::vector<const BenchRow*>> lines;
    double minDb = 1e9, maxDb = -1e9;
    for (const BenchRow& r : rows) {
        if (r.renderer != "fovea-gpu" || !std::isfinite(r.psnrRef))
            continue;
        lines[QStringLiteral("%1 %2x%3").arg(r.scene).arg(r.width).arg(r.height)].push_back(&r);
        minDb = std::min(minDb, r.psnrRef);
        maxDb = std::max(maxDb, r.psnrRef);
    }
    if (lines.empty())
        return false;
    minDb = std::floor(minDb - 1);
    maxDb = std::ceil(maxDb + 1);
    QImage img(720, 460, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const PlotArea area;
    const int left = area.left, top = area.top, w = area.w, h = area.h;
    drawAxes(p, img.width(), area, title, "context scale factor s", "PSNR vs reference, dB",
             [](int t) { return QString::number(t / 4.0, 'f', 2); },
             [&](int t) { return QString::number(minDb + (maxDb - minDb) * t / 4, 'f', 1); });
    int i = 0;
    for (auto& [name, points] : lines) {
        std::sort(points.begin(), points.end(), [](auto* a, auto* b) { return a->contextScale < b->contextScale; });
        const QColor colour = Palette[i % 6];
        p.setPen(QPen(colour, 2));
        p.setBrush(colour);
        QPointF previous;
        for (size_t k = 0; k < points.size(); ++k) {
            const QPointF pt(left + points[k]->contextScale * w,
                             top + h - (points[k]->psnrRef - minDb) / (maxDb - minDb) * h);
            if (k > 0)
                p.drawLine(previous, pt);
            p.drawEllipse(pt, 4, 4);
            previous = pt;
        }
        p.drawText(QRect(left + 10, top + 10 + 18 * i, 300, 16), Qt::AlignLeft, name);
        ++i;
    }
    return img.save(path, "PNG");
}

} // namespace fovea::bench

namespace fovea::bench {

bool writeRoiSweepPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows) {
    std::map<QString, std::vector<const BenchRow*>> lines;
    double maxMs = 1;
    for (const BenchRow& r : rows) {
        lines[r.renderer + " " + r.variant].push_back(&r);
        maxMs = std::max(maxMs, r.msMedian);
    }
    if (lines.empty())
        return false;
    QImage img(760, 480, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const PlotArea area{70, 50, 600, 340};
    const int left = area.left, top = area.top, w = area.w, h = area.h;
    drawAxes(p, img.width(), area, title, "ROI area, % of the view", "median ms per frame",
             [](int t) { return QString::number(t * 25); },
             [&](int t) { return QString::number(maxMs * t / 4, 'f', 0); });
    auto at = [&](double fraction, double ms) { return QPointF(left + fraction * w, top + h - ms / maxMs * h); };
    int i = 0;
    for (auto& [name, points] : lines) {
        std::sort(points.begin(), points.end(), [](auto* a, auto* b) { return a->roiFraction < b->roiFraction; });
        const QColor colour = Palette[i % 6];
        p.setPen(QPen(colour, 2, points.size() == 1 ? Qt::DashLine : Qt::SolidLine));
        p.setBrush(colour);
        if (points.size() == 1) { // a baseline: the same at every ROI size
            p.drawLine(at(0, points[0]->msMedian), at(1, points[0]->msMedian));
        } else {
            for (size_t k = 0; k < points.size(); ++k) {
                const QPointF pt = at(points[k]->roiFraction, points[k]->msMedian);
                if (k > 0)
                    p.drawLine(at(points[k - 1]->roiFraction, points[k - 1]->msMedian), pt);
                p.drawEllipse(pt, 3, 3);
            }
        }
        p.drawText(QRect(left + 10, top + 8 + 16 * i, 400, 16), Qt::AlignLeft,
                   QStringLiteral("%1 (%2 dB at the largest ROI)").arg(name).arg(points.back()->psnrRef, 0, 'f', 1));
        ++i;
    }
    return img.save(path, "PNG");
}

} // namespace fovea::bench

namespace fovea::bench {

namespace {

using Curves = std::vector<std::pair<QString, std::vector<std::pair<double, double>>>>;
// Names a curve: where its legend goes (the i-th of them) and what it says.
using Legend = std::function<std::pair<QRect, QString>(const PlotArea&, int i, const QString& name,
                                                       const std::vector<std::pair<double, double>>& points)>;

// Polylines over linear axes from 0 to the largest x and to maxY (<= 0: the
// largest y, plus a tenth), with dots on the points when `dots`.
bool writeCurves(const QString& path, const QString& title, const QString& xLabel, const QString& yLabel,
                 const Curves& curves, double maxY, int yDecimals, bool dots, const Legend& legend) {
    double maxX = 1, largestY = 1;
    for (const auto& [name, points] : curves)
        for (auto [x, y] : points) {
            maxX = std::max(maxX, x);
            largestY = std::max(largestY, y);
        }
    if (maxY <= 0)
        maxY = largestY * 1.1;
    QImage img(760, 480, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const PlotArea area{70, 50, 600, 340};
    drawAxes(p, img.width(), area, title, xLabel, yLabel, [&](int t) { return QString::number(maxX * t / 4, 'f', 0); },
             [&](int t) { return QString::number(maxY * t / 4, 'f', yDecimals); });
    auto at = [&](double x, double y) {
        return QPointF(area.left + x / maxX * area.w, area.top + area.h - std::clamp(y, 0.0, maxY) / maxY * area.h);
    };
    int i = 0;
    for (const auto& [name, points] : curves) {
        p.setPen(QPen(Palette[i % 6], 2));
        for (size_t k = 1; k < points.size(); ++k)
            p.drawLine(at(points[k - 1].first, points[k - 1].second), at(points[k].first, points[k].second));
        if (dots)
            for (auto [x, y] : points)
                p.drawEllipse(at(x, y), 3, 3);
        const auto [where, text] = legend(area, i, name, points);
        p.drawText(where, Qt::AlignRight, text);
        ++i;
    }
    return img.save(path, "PNG");
}

} // namespace

bool writeCurvePlot(const QString& path, const QString& title, const QString& xLabel, const QString& yLabel,
                    const Curves& curves) {
    return writeCurves(path, title, xLabel, yLabel, curves, 1.0, 2, false,
                       [](const PlotArea& a, int i, const QString& name, const auto& points) {
                           const double end = points.empty() ? 0 : points.back().first;
                           return std::pair{QRect(a.left + a.w - 290, a.top + a.h - 24 - 16 * i, 280, 16),
                                            QStringLiteral("%1: all of it after %2 ms").arg(name).arg(end, 0, 'f', 0)};
                       });
}

bool writeLinePlot(const QString& path, const QString& title, const QString& xLabel, const QString& yLabel,
                   const Curves& curves) {
    return writeCurves(path, title, xLabel, yLabel, curves, 0.0, 0, true,
                       [](const PlotArea& a, int i, const QString& name, const auto&) {
                           return std::pair{QRect(a.left + a.w - 290, a.top + 8 + 16 * i, 280, 16), name};
                       });
}

} // namespace fovea::bench
