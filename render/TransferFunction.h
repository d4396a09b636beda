#pragma once

#include <QJsonValue>
#include <QString>

#include <optional>
#include <vector>

namespace fovea {

struct Rgb {
    double r = 0, g = 0, b = 0;
    friend bool operator==(Rgb, Rgb) = default;
};

// A window/level setting: a grey ramp from level - width/2 to level + width/2.
struct WindowLevel {
    double level = 50;
    double width = 350;
    friend bool operator==(WindowLevel, WindowLevel) = default;
};

// vtkPiecewiseFunction + vtkColorTransferFunction semantics: piecewise-linear
// opacity (per opacity unit distance) and RGB over the data value, clamped to
// the end points outside their range.
class TransferFunction {
  public:
    struct OpacityPoint {
        double value, opacity;
        friend bool operator==(OpacityPoint, OpacityPoint) = default;
    };
    struct ColorPoint {
        double value;
        Rgb color;
        friend bool operator==(ColorPoint, ColorPoint) = default;
    };

    // Clear everywhere, white. Out of line: GCC 12 reports the inlined
    // initializer lists as maybe-uninitialized in release builds.
    TransferFunction();
    // Points are sorted by value; throws std::invalid_argument on empty lists
    // or values that are not finite.
    TransferFunction(std::vector<OpacityPoint> opacity, std::vector<ColorPoint> color);
    static TransferFunction fromWindowLevel(WindowLevel window);

    double opacityAt(double value) const;
    Rgb colorAt(double value) const;
    const std::vector<OpacityPoint>& opacityPoints() const { return m_opacity; }
    const std::vector<ColorPoint>& colorPoints() const { return m_color; }
    // Set when the TF was made from a window/level, so it saves as one.
    std::optional<WindowLevel> windowLevel() const { return m_window; }

    // The scene-file form: {"opacity": [[v, a], ...], "color": [[v, r, g, b], ...]}
    // or {"window": {"level": L, "width": W}}.
    QJsonValue toJson() const;
    // Returns nullopt and sets *error (one line) when the JSON is malformed.
    static std::optional<TransferFunction> fromJson(const QJsonValue& json, QString* error);

    friend bool operator==(const TransferFunction&, const TransferFunction&) = default;

  private:
    std::vector<OpacityPoint> m_opacity;
    std::vector<ColorPoint> m_color;
    std::optional<WindowLevel> m_window;
};

} // namespace fovea
