#pragma once

#include "VolumeLoader.h"

#include "PoolHandOff.h"

#include <QObject>
#include <QPointer>
#include <QProgressDialog> // QPointer needs the complete types

#include <functional>
#include <memory>

class QTimer;
class QWidget;

namespace fovea {

// What File → Open does with a path: "phantom:NAME", a NRRD / MHA / NIfTI
// file, or a DICOM file, folder or DICOMDIR. A DICOM folder with several
// image series first shows a chooser (seriesChooserDialog, its list
// seriesList); everything loads in the background under a cancellable
// progress dialog (loadProgressDialog). Each open() ends in exactly one of
// loaded(), failed() (one plain-words line naming the file) or cancelled().
//
// No dialog blocks: they are shown with QDialog::open(), so tests drive them
// through findChild on the dialog parent, or skip the chooser with
// autoSeriesUid.
class OpenVolumeFlow : public QObject {
    Q_OBJECT
    // Non-empty: load this series without asking (tests and automation); a
    // folder without it fails.
    Q_PROPERTY(QString autoSeriesUid READ autoSeriesUid WRITE setAutoSeriesUid)
  public:
    // Dialogs are children of `dialogParent` (window-modal to it when shown).
    explicit OpenVolumeFlow(QWidget* dialogParent = nullptr);
    // Cancels what is running and waits for it, emitting nothing.
    ~OpenVolumeFlow() override;

    // Starts opening `path` (a DICOM folder: the series `seriesUid` without
    // asking, when given). A load already running is cancelled first (its
    // cancelled() comes before anything of this one).
    void open(const QString& path, const QString& seriesUid = {});
    // Stops what is running; cancelled() follows once the work has stopped.
    void cancel();
    bool isBusy() const { return m_job != nullptr; }
    QString currentPath() const;

    QString autoSeriesUid() const { return m_autoSeriesUid; }
    void setAutoSeriesUid(const QString& uid) { m_autoSeriesUid = uid; }

    QDialog* seriesChooser() const { return m_chooser; }
    QProgressDialog* progressDialog() const { return m_progressDialog; }

  signals:
    void seriesChooserShown();
    // Slices decoded of the slice count (DICOM); 0 of 0 while the amount is unknown.
    void progressChanged(qint64 done, qint64 total);
    void loaded(const fovea::LoadedVolume& volume, const QString& path);
    void failed(const QString& message);
    void cancelled();

  private:
    struct Job;
    struct Outcome;

    void onScanned(const std::shared_ptr<Job>& job);
    void showSeriesChooser(const std::shared_ptr<Job>& job);
    void startLoad(const std::shared_ptr<Job>& job, int seriesIndex);
    void run(const std::shared_ptr<Job>& job, std::function<void()> work,
             void (OpenVolumeFlow::*done)(const std::shared_ptr<Job>&));
    void onLoaded(const std::shared_ptr<Job>& job);
    void finish(const std::function<void()>& emitOutcome);
    void showProgress(const QString& text);
    void pollProgress();
    static LoadProgress progressOf(Job* job);
    void closeDialogs();

    QPointer<QWidget> m_dialogParent;
    QString m_autoSeriesUid;
    std::shared_ptr<Job> m_job;     // null when idle
    PoolHandOff m_pool{this};       // the job's background part, if any
    QPointer<QProgressDialog> m_progressDialog;
    QPointer<QDialog> m_chooser;
    QTimer* m_progressTimer;
};

} // namespace fovea
