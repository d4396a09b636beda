#pragma once

#include "TransferFunction.h"

#include <QDockWidget>

class QComboBox;
class QDoubleSpinBox;

namespace fovea {

struct WindowPreset {
    QString name;
    WindowLevel window;
};

// CT window presets, read from resources/presets/windows.json.
QList<WindowPreset> windowPresets();

// Level and width of the grey-ramp transfer function, with CT presets.
class WindowLevelDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit WindowLevelDock(QWidget* parent = nullptr);
    WindowLevel window() const;
    void setWindow(WindowLevel window); // does not emit

  signals:
    void windowChanged(fovea::WindowLevel window);

  private:
    void emitWindow();
    void showMatchingPreset();

    QComboBox* m_presets;
    QDoubleSpinBox* m_level;
    QDoubleSpinBox* m_width;
};

} // namespace fovea
