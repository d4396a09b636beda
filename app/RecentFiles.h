#pragma once

#include <QObject>
#include <QStringList>

#include <memory>

class QMenu;

namespace fovea {

// The last volumes opened, newest first, kept in QSettings under one key, and
// a menu to reopen them: one action per path (recentFile0, recentFile1, ...)
// and "Clear" (clearRecentFilesAction).
class RecentFiles : public QObject {
    Q_OBJECT
  public:
    static constexpr int MaxCount = 8;

    explicit RecentFiles(QObject* parent = nullptr, const QString& settingsKey = QStringLiteral("recentFiles"));
    ~RecentFiles() override;

    QStringList paths() const { return m_paths; }
    // Moves `path` to the front (adding it if new) and saves the list.
    void add(const QString& path);
    void remove(const QString& path);
    void clear();
    // Owned by this object and kept up to date; add it to a menu bar or menu
    // with QMenu::addMenu(QMenu*), which does not take it over.
    QMenu* menu() const { return m_menu.get(); }

  signals:
    void openRequested(const QString& path);
    void changed();

  private:
    void save();
    void rebuildMenu();

    QString m_key;
    QStringList m_paths;
    std::unique_ptr<QMenu> m_menu;
    bool m_triggering = false; // inside one of the menu's actions' triggered()
};

} // namespace fovea
