#pragma once

#include "PacsClient.h"
#include "PacsSettings.h"
#include "StudyIndex.h"

#include <QDockWidget>
#include <QFutureWatcher>
#include <atomic>
#include <memory>

class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTimer;
class QTreeWidget;
class QTreeWidgetItem;

namespace fovea {

// The study browser (objectName studyBrowser): the local folders the user
// added, as a patient -> study -> series tree with each series' thumbnail,
// searched by patient name or ID, study date range and modality. Adding a
// folder or Re-scan indexes in the background (StudyIndex) with progress in
// the dock; a double-click on a series opens it through the usual load flow.
class StudyBrowserDock : public QDockWidget {
    Q_OBJECT
  public:
    // `databaseFile` empty: StudyIndex::defaultDatabaseFile().
    explicit StudyBrowserDock(QWidget* parent = nullptr, const QString& databaseFile = {});
    ~StudyBrowserDock() override;

    // Adds the folder and indexes it in the background; indexed() follows.
    void addFolder(const QString& folder);
    void rescanAll();

    // The source the tree lists: 0 the local folders, i > 0 the PACS node i - 1.
    void setSource(int index);
    int source() const;
    // The PACS preferences changed (the settings page): the source list follows.
    void reloadPacsNodes();
    void showPacsNodesDialog();
    // C-FIND on the chosen node with the search fields; pacsSearched() follows.
    void searchPacs();
    // Retrieves a series of the last PACS search into the local index's
    // retrieved folder, then opens it; retrieveFinished() follows.
    void retrieveSeries(const QString& seriesUid);
    void cancelRetrieve();
    // Where retrieved series land: <data>/retrieved/<study>/<series>.
    static QString retrievedFolder();
    QTreeWidget* tree() const { return m_tree; }

  signals:
    void openSeriesRequested(const QString& folder, const QString& seriesUid);
    void indexed();
    void pacsSearched();
    void retrieveFinished(bool complete);

  private:
    void buildUi();
    void startIndexing(const QStringList& folders);
    void refresh();
    void showProgress();
    QTreeWidgetItem* seriesItem(const IndexedSeries& s);
    void populate(const std::vector<IndexedSeries>& series);
    StudyFilter currentFilter() const;
    struct RemoteSearch {
        std::vector<IndexedSeries> series;
        QString error;
    };
    struct Retrieved {
        RetrieveResult result;
        QString folder, seriesUid, error;
    };

    QString m_databaseFile;
    std::unique_ptr<StudyIndex> m_index; // the GUI thread's connection: queries
    QFutureWatcher<QString>* m_watcher;  // a re-scan; its result the error, if any
    std::shared_ptr<std::atomic<bool>> m_cancel;
    std::shared_ptr<std::atomic<int>> m_done, m_total;
    QTimer* m_progressTimer;
    QLineEdit* m_search;
    QLineEdit* m_dateFrom;
    QLineEdit* m_dateTo;
    QComboBox* m_modality;
    QPushButton* m_addFolder;
    QPushButton* m_rescan;
    QTreeWidget* m_tree;
    QLabel* m_status;
    QComboBox* m_source;
    QPushButton* m_searchPacs;
    QPushButton* m_cancelRetrieve;
    PacsPreferences m_pacs;
    std::vector<IndexedSeries> m_remote; // the last PACS search
    QFutureWatcher<RemoteSearch>* m_searchWatcher;
    QFutureWatcher<Retrieved>* m_retrieveWatcher;
    std::shared_ptr<std::atomic<int>> m_received, m_remaining;
    std::shared_ptr<std::atomic<bool>> m_retrieveCancel;
};

} // namespace fovea
