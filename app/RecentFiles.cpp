#include "RecentFiles.h"

#include <QAction>
#include <QDir>
#include <QFileInfo>
#include <QMenu>
#include <QScopedValueRollback>
#include <QSettings>

namespace fovea {
namespace {

// "&1 head.nrrd  (/data/ct)": the name first, where it is after; a phantom as it is.
QString actionText(int index, const QString& path) {
    QString shown = path;
    if (!path.startsWith("phantom:")) {
        const QFileInfo info(path);
        shown = QStringLiteral("%1  (%2)").arg(info.fileName(), QDir::toNativeSeparators(info.absolutePath()));
    }
    shown.replace('&', "&&"); // a file name with & must not become a shortcut
    return QStringLiteral("&%1 %2").arg(index + 1).arg(shown);
}

} // namespace

RecentFiles::RecentFiles(QObject* parent, const QString& settingsKey)
    : QObject(parent), m_key(settingsKey), m_menu(std::make_unique<QMenu>(tr("Open &Recent"))) {
    m_menu->setObjectName("recentFilesMenu");
    m_menu->setAccessibleName("recentFilesMenu");
    for (const QString& path : QSettings().value(m_key).toStringList())
        if (!path.isEmpty() && !m_paths.contains(path) && m_paths.size() < MaxCount)
            m_paths.append(path);
    rebuildMenu();
}

RecentFiles::~RecentFiles() = default;

void RecentFiles::add(const QString& path) {
    if (path.isEmpty())
        return;
    m_paths.removeAll(path);
    m_paths.prepend(path);
    while (m_paths.size() > MaxCount)
        m_paths.removeLast();
    save();
}

void RecentFiles::remove(const QString& path) {
    if (m_paths.removeAll(path) > 0)
        save();
}

void RecentFiles::clear() {
    m_paths.clear();
    save();
}

void RecentFiles::save() {
    QSettings().setValue(m_key, m_paths);
    rebuildMenu();
    emit changed();
}

void RecentFiles::rebuildMenu() {
    // While one of our actions is emitting triggered(), it must outlive its own
    // signal: then the old actions go later, out of findChild's reach meanwhile.
    for (QAction* old : m_menu->actions()) {
        m_menu->removeAction(old);
        if (m_triggering) {
            old->setParent(nullptr);
            old->deleteLater();
        } else {
            delete old;
        }
    }
    for (int i = 0; i < m_paths.size(); ++i) {
        const QString path = m_paths[i];
        QAction* action = m_menu->addAction(actionText(i, path));
        action->setObjectName(QStringLiteral("recentFile%1").arg(i));
        action->setToolTip(path);
        action->setData(path);
        connect(action, &QAction::triggered, this, [this, path] {
            const QScopedValueRollback triggering(m_triggering, true);
            emit openRequested(path);
        });
    }
    if (m_paths.isEmpty()) {
        QAction* none = m_menu->addAction(tr("No recent files"));
        none->setObjectName("noRecentFilesAction");
        none->setEnabled(false);
    }
    m_menu->addSeparator();
    QAction* clearAction = m_menu->addAction(tr("&Clear"), this, [this] {
        const QScopedValueRollback triggering(m_triggering, true);
        clear();
    });
    clearAction->setObjectName("clearRecentFilesAction");
    clearAction->setEnabled(!m_paths.isEmpty());
}

} // namespace fovea
