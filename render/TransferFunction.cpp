#include "TransferFunction.h"

#include <QJsonArray>
#include <QJsonObject>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fovea {
namespace {

template <typename Point, typename Get>
auto interpolate(const std::vector<Point>& points, double value, Get get) {
    if (value <= points.front().value)
        return get(points.front());
    if (value >= points.back().value)
        return get(points.back());
    const auto upper = std::upper_bound(points.begin(), points.end(), value,
                                        [](double v, const Point& p) { return v < p.value; });
    const Point& hi = *upper;
    const Point& lo = *(upper - 1);
    const double span = hi.value - lo.value;
    const double t = span > 0 ? (value - lo.value) / span : 1.0;
    return get(lo) * (1.0 - t) + get(hi) * t;
}

struct RgbArith {
    Rgb c;
    friend RgbArith operator*(RgbArith a, double s) { return {{a.c.r * s, a.c.g * s, a.c.b * s}}; }
    friend RgbArith operator+(RgbArith a, RgbArith b) {
        return {{a.c.r + b.c.r, a.c.g + b.c.g, a.c.b + b.c.b}};
    }
};

// TF values beyond this are no data value any reader produces, and the
// arithmetic on them (window ends, spans) would overflow.
constexpr double MaxTfValue = 1e30;
constexpr size_t MaxTfPoints = 4096;

bool readNumbers(const QJsonValue& v, qsizetype count, double* out) {
    if (!v.isArray() || v.toArray().size() != count)
        return false;
    const QJsonArray a = v.toArray();
    for (qsizetype i = 0; i < count; ++i) {
        if (!a[i].isDouble() || !std::isfinite(a[i].toDouble()))
            return false;
        out[i] = a[i].toDouble();
    }
    return true;
}

} // namespace

TransferFunction::TransferFunction() : m_opacity{{0.0, 0.0}}, m_color{{0.0, {1, 1, 1}}} {}

TransferFunction::TransferFunction(std::vector<OpacityPoint> opacity, std::vector<ColorPoint> color)
    : m_opacity(std::move(opacity)), m_color(std::move(color)) {
    if (m_opacity.empty() || m_color.empty())
        throw std::invalid_argument("a transfer function needs at least one opacity and one colour point");
    auto byValue = [](const auto& a, const auto& b) { return a.value < b.value; };
    std::stable_sort(m_opacity.begin(), m_opacity.end(), byValue);
    std::stable_sort(m_color.begin(), m_color.end(), byValue);
}

TransferFunction TransferFunction::fromWindowLevel(WindowLevel window) {
    const double lo = window.level - 0.5 * window.width;
    const double hi = window.level + 0.5 * window.width;
    TransferFunction tf({{lo, 0.0}, {hi, 1.0}}, {{lo, {0, 0, 0}}, {hi, {1, 1, 1}}});
    tf.m_window = window;
    return tf;
}

double TransferFunction::opacityAt(double value) const {
    return interpolate(m_opacity, value, [](const OpacityPoint& p) { return p.opacity; });
}

Rgb TransferFunction::colorAt(double value) const {
    return interpolate(m_color, value, [](const ColorPoint& p) { return RgbArith{p.color}; }).c;
}

QJsonValue TransferFunction::toJson() const {
    if (m_window)
        return QJsonObject{{"window", QJsonObject{{"level", m_window->level}, {"width", m_window->width}}}};
    QJsonArray opacity, color;
    for (const auto& p : m_opacity)
        opacity.append(QJsonArray{p.value, p.opacity});
    for (const auto& p : m_color)
        color.append(QJsonArray{p.value, p.color.r, p.color.g, p.color.b});
    return QJsonObject{{"opacity", opacity}, {"color", color}};
}

std::optional<TransferFunction> TransferFunction::fromJson(const QJsonValue& json, QString* error) {
    auto fail = [&](const QString& why) {
        if (error)
            *error = why;
        return std::nullopt;
    };
    if (!json.isObject())
        return fail("a transfer function must be an object");
    const QJsonObject o = json.toObject();
    if (o.contains("window")) {
        const QJsonObject w = o["window"].toObject();
        if (!w["level"].isDouble() || !w["width"].isDouble())
            return fail("\"window\" needs numeric \"level\" and \"width\"");
        const double width = w["width"].toDouble(), level = w["level"].toDouble();
        if (!(width > 0) || !(width <= MaxTfValue))
            return fail(QStringLiteral("window width is %1; it must be above 0 and at most 1e30").arg(width));
        if (!(std::abs(level) <= MaxTfValue))
            return fail(QStringLiteral("window level is %1; it must be within ±1e30").arg(level));
        return fromWindowLevel({w["level"].toDouble(), width});
    }
    if (!o["opacity"].isArray() || !o["color"].isArray())
        return fail("a transfer function needs \"opacity\" and \"color\" arrays, or a \"window\"");
    std::vector<OpacityPoint> opacity;
    for (const QJsonValue& v : o["opacity"].toArray()) {
        double n[2];
        if (!readNumbers(v, 2, n) || n[1] < 0 || n[1] > 1 || std::abs(n[0]) > MaxTfValue)
            return fail("opacity points are [value, opacity] with opacity in 0..1 and the value within ±1e30");
        opacity.push_back({n[0], n[1]});
    }
    std::vector<ColorPoint> color;
    for (const QJsonValue& v : o["color"].toArray()) {
        double n[4];
        if (!readNumbers(v, 4, n) || std::abs(n[0]) > MaxTfValue ||
            std::any_of(n + 1, n + 4, [](double c) { return c < 0 || c > 1; }))
            return fail("colour points are [value, r, g, b] with colours in 0..1 and the value within ±1e30");
        color.push_back({n[0], {n[1], n[2], n[3]}});
    }
    if (opacity.empty() || color.empty())
        return fail("a transfer function needs at least one opacity and one colour point");
    if (opacity.size() > MaxTfPoints || color.size() > MaxTfPoints)
        return fail(QStringLiteral("a transfer function has at most %1 points of each kind").arg(MaxTfPoints));
    return TransferFunction(std::move(opacity), std::move(color));
}

} // namespace fovea
