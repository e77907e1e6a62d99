#include "trailpatch/gui/annotator.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMainWindow>
#include <QMessageBox>
#include <QPixmap>
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>
#include <QTimer>
#include <QVBoxLayout>
#include <QWidget>

#include <xcb/xcb.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>

#include "trailpatch/gui/footstep_panel.h"
#include "trailpatch/gui/image_view.h"
#include "trailpatch/gui/video_source.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

QString Num(double v, int digits) { return QString::number(v, 'f', digits); }
QString Q(const std::string& s) { return QString::fromStdString(s); }

MouseButton ButtonOf(Qt::MouseButton b) {
  return b == Qt::LeftButton ? MouseButton::kLeft : b == Qt::RightButton ? MouseButton::kRight : MouseButton::kOther;
}

std::unique_ptr<VideoSource> OpenVideo(const std::string& path) {
  return path.empty() ? nullptr : std::make_unique<VideoSource>(path);
}
std::optional<VideoInfo> InfoOf(const VideoSource* v) {
  if (!v) return std::nullopt;
  return VideoInfo{v->path(), v->frame_count(), v->fps()};
}

struct KeyBinding {
  QKeySequence keys;
  const char* help;
  std::function<void()> run;
};

class AnnotatorWindow : public QMainWindow {
 public:
  AnnotatorWindow(const Recording& recording, AnnotationSession* session,
                  const AnnotatorOptions& options)
      : options_(options),
        video_(OpenVideo(options.video_path)),
        ctl_(recording, session, options, InfoOf(video_.get())) {
    BuildUi();
    BuildKeys();
    image_->setFocus();  // Keys go to the window's shortcuts, not to a text field.
    Show(ctl_.Start());
  }

 protected:
  void closeEvent(QCloseEvent* e) override {
    std::string error;
    if (!ctl_.SaveIfNeeded(&error)) {
      const auto answer = QMessageBox::question(
          this, "trailpatch annotate",
          QString("The last change could not be saved:\n%1\n\nQuit anyway and lose it?").arg(Q(error)));
      if (answer != QMessageBox::Yes) {
        e->ignore();
        return;
      }
    }
    e->accept();
  }
  void moveEvent(QMoveEvent* e) override {
    QMainWindow::moveEvent(e);
    ScheduleLayout();
  }
  void resizeEvent(QResizeEvent* e) override {
    QMainWindow::resizeEvent(e);
    ScheduleLayout();
  }
  void showEvent(QShowEvent* e) override {
    QMainWindow::showEvent(e);
    ScheduleLayout();
  }
  bool eventFilter(QObject* watched, QEvent* e) override {
    if (e->type() == QEvent::Move || e->type() == QEvent::Resize) ScheduleLayout();
    return QMainWindow::eventFilter(watched, e);
  }

 private:
  // ----- UI construction --------------------------------------------------------------------
  void BuildUi() {
    setWindowTitle(QString("trailpatch annotate - %1").arg(Q(ctl_.session().path())));
    auto* central = new QWidget(this);
    auto* top = new QHBoxLayout(central);

    auto* left = new QVBoxLayout();
    const Intrinsics& k = ctl_.recording().intrinsics();
    image_ = new ImageView(k.width, k.height, options_.scale, central);
    left->addWidget(image_, 0, Qt::AlignLeft | Qt::AlignTop);
    slider_ = new QSlider(Qt::Horizontal, central);
    slider_->setRange(0, static_cast<int>(std::max<long long>(0, ctl_.LastFrame())));
    slider_->setFocusPolicy(Qt::NoFocus);
    left->addWidget(slider_);
    frame_label_ = new QLabel(central);
    left->addWidget(frame_label_);
    left->addStretch(1);
    top->addLayout(left);

    auto* right = new QVBoxLayout();
    if (video_) right->addWidget(BuildVideoPane(central));
    panel_ = new FootstepPanel(&ctl_, [this](const AnnotatorChange& c) { Show(c); }, [this] { image_->setFocus(); }, central);
    right->addWidget(panel_);
    auto* list_box = new QGroupBox("Footsteps (click: jump)", central);
    auto* list_layout = new QVBoxLayout(list_box);
    list_ = new QListWidget(list_box);
    list_->setFocusPolicy(Qt::NoFocus);
    list_->setMinimumWidth(360);
    list_layout->addWidget(list_);
    right->addWidget(list_box, 1);
    // The list moves when the panel above it changes size: keep --layout-out current.
    list_box->installEventFilter(this);
    top->addLayout(right, 1);
    setCentralWidget(central);
    statusBar()->setSizeGripEnabled(false);

    image_->on_press = [this](Qt::MouseButton b, const Eigen::Vector2d& p) { Show(ctl_.Press(ButtonOf(b), p)); };
    image_->on_move = [this](const Eigen::Vector2d& p) {
      if (ctl_.Drag(p)) Refresh();
    };
    image_->on_release = [this](Qt::MouseButton b, const Eigen::Vector2d& p) { Show(ctl_.Release(ButtonOf(b), p)); };
    QObject::connect(slider_, &QSlider::valueChanged, this, [this](int v) {
      if (v != ctl_.frame()) Show(ctl_.GoToFrame(v));
    });
    QObject::connect(list_, &QListWidget::itemClicked, this, [this](QListWidgetItem* it) { JumpTo(it); });
    QObject::connect(list_, &QListWidget::itemActivated, this, [this](QListWidgetItem* it) { JumpTo(it); });
  }

  QWidget* BuildVideoPane(QWidget* parent) {
    const VideoSync& sync = *ctl_.video_sync();
    auto* box = new QGroupBox(QString("Subject video: %1").arg(Q(video_->path())), parent);
    auto* v = new QVBoxLayout(box);
    video_view_ = new QLabel(box);
    video_view_->setFixedSize(400, 300);
    video_view_->setAlignment(Qt::AlignCenter);
    video_view_->setStyleSheet("background: black; color: white");
    v->addWidget(video_view_);
    video_slider_ = new QSlider(Qt::Horizontal, box);
    video_slider_->setRange(0, static_cast<int>(std::max<long long>(0, video_->frame_count() - 1)));
    video_slider_->setFocusPolicy(Qt::NoFocus);
    v->addWidget(video_slider_);
    video_label_ = new QLabel(box);
    v->addWidget(video_label_);
    auto* row = new QHBoxLayout();
    row->addWidget(new QLabel("sync offset [frames]", box));
    offset_spin_ = new QDoubleSpinBox(box);
    offset_spin_->setRange(-1e7, 1e7);
    offset_spin_->setDecimals(1);
    offset_spin_->setValue(sync.offset_frames());
    offset_spin_->setFocusPolicy(Qt::ClickFocus);
    row->addWidget(offset_spin_);
    follow_box_ = new QCheckBox("follow recording (K)", box);
    follow_box_->setChecked(sync.follows());
    follow_box_->setFocusPolicy(Qt::NoFocus);
    row->addWidget(follow_box_);
    auto* sync_button = new QPushButton("sync here (O)", box);
    sync_button->setFocusPolicy(Qt::NoFocus);
    row->addWidget(sync_button);
    v->addLayout(row);

    QObject::connect(video_slider_, &QSlider::valueChanged, this, [this](int f) { Show(ctl_.ShowVideoFrame(f)); });
    QObject::connect(offset_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
                     [this](double o) { Show(ctl_.SetVideoOffset(o)); });
    QObject::connect(follow_box_, &QCheckBox::toggled, this, [this](bool on) { Show(ctl_.SetVideoFollows(on)); });
    QObject::connect(sync_button, &QPushButton::clicked, this, [this] { SyncHere(); });
    return box;
  }

  // One row per key: the table is the help text too, so it is kept whole.
  void BuildKeys() {
    auto step = [this](long long d) { Show(ctl_.StepFrames(d)); };
    auto act = [this](AnnotatorChange (AnnotatorController::*f)()) { return [this, f] { Show((ctl_.*f)()); }; };
    auto foot = [this](Foot f) { return [this, f] { Show(ctl_.SetFoot(f)); }; };
    auto video = [this](long long d) { return [this, d] { Show(ctl_.StepVideo(d)); }; };
    bindings_ = {
        {QKeySequence(Qt::Key_Right), "next frame", [=] { step(1); }},
        {QKeySequence(Qt::Key_Left), "previous frame", [=] { step(-1); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_Right), "10 frames forward", [=] { step(10); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_Left), "10 frames back", [=] { step(-10); }},
        {QKeySequence(Qt::Key_PageDown), "100 frames forward", [=] { step(100); }},
        {QKeySequence(Qt::Key_PageUp), "100 frames back", [=] { step(-100); }},
        {QKeySequence(Qt::Key_Home), "first frame", [this] { Show(ctl_.GoToFrame(0)); }},
        {QKeySequence(Qt::Key_End), "last frame", [this] { Show(ctl_.GoToFrame(ctl_.LastFrame())); }},
        {QKeySequence(Qt::Key_N), "next frame with footsteps", [this] { Show(ctl_.JumpAnnotated(+1)); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_N), "previous frame with footsteps", [this] { Show(ctl_.JumpAnnotated(-1)); }},
        {QKeySequence(Qt::Key_Delete), "delete the selected footstep", act(&AnnotatorController::DeleteSelected)},
        {QKeySequence(Qt::Key_Backspace), "delete the selected footstep", act(&AnnotatorController::DeleteSelected)},
        {QKeySequence(Qt::CTRL | Qt::Key_Z), "undo", act(&AnnotatorController::Undo)},
        {QKeySequence(Qt::CTRL | Qt::Key_Y), "redo", act(&AnnotatorController::Redo)},
        {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), "redo", act(&AnnotatorController::Redo)},
        {QKeySequence(Qt::Key_L), "foot: left (selected footstep and new ones)", foot(Foot::kLeft)},
        {QKeySequence(Qt::Key_R), "foot: right (selected footstep and new ones)", foot(Foot::kRight)},
        {QKeySequence(Qt::Key_U), "foot: unknown", foot(Foot::kUnknown)},
        {QKeySequence(Qt::Key_S), "next subject (from --subjects and the file)", act(&AnnotatorController::CycleSubject)},
        {QKeySequence(Qt::SHIFT | Qt::Key_S), "type a subject", [this] { FocusField(panel_->subject_edit()); }},
        {QKeySequence(Qt::Key_T), "type a trail", [this] { FocusField(panel_->trail_edit()); }},
        {QKeySequence(Qt::Key_P), "pass + 1", [this] { panel_->StepPass(1); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_P), "pass - 1", [this] { panel_->StepPass(-1); }},
        {QKeySequence(Qt::Key_E), "type a note for the selected footstep", [this] { FocusField(panel_->note_edit()); }},
        {QKeySequence(Qt::Key_D), "show RGB / colourised depth", act(&AnnotatorController::ToggleDepth)},
        {QKeySequence(Qt::Key_Comma), "video: previous frame", video(-1)},
        {QKeySequence(Qt::Key_Period), "video: next frame", video(1)},
        {QKeySequence(Qt::Key_Less), "video: 10 frames back", video(-10)},
        {QKeySequence(Qt::Key_Greater), "video: 10 frames forward", video(10)},
        {QKeySequence(Qt::Key_K), "video: follow the recording (toggle)", act(&AnnotatorController::ToggleVideoFollows)},
        {QKeySequence(Qt::Key_O), "video: sync here (this video frame = this recording frame)", [this] { SyncHere(); }},
        {QKeySequence(Qt::Key_Escape), "deselect, back to the image", [this] { Show(ctl_.Select(0)); image_->setFocus(); }},
        {QKeySequence(Qt::Key_H), "help", [this] { Help(); }},
        {QKeySequence(Qt::Key_F1), "help", [this] { Help(); }},
        {QKeySequence(Qt::Key_Q), "quit (everything is already saved)", [this] { close(); }},
        {QKeySequence(Qt::CTRL | Qt::Key_Q), "quit", [this] { close(); }},
    };
    for (const KeyBinding& b : bindings_) {
      auto* a = new QAction(this);
      a->setShortcut(b.keys);
      a->setShortcutContext(Qt::WindowShortcut);
      const std::function<void()> run = b.run;
      QObject::connect(a, &QAction::triggered, this, [run] { run(); });
      addAction(a);
    }
  }

  void Help() {
    QString text = "<b>Mouse</b> on the image: left click adds a footstep, drag one to move it, "
                   "right click deletes it.<br><b>Keys</b><table>";
    for (const KeyBinding& b : bindings_)
      text += QString("<tr><td>%1&nbsp;&nbsp;</td><td>%2</td></tr>")
                  .arg(b.keys.toString(QKeySequence::NativeText).toHtmlEscaped(), b.help);
    text += "</table><br>Every change is saved at once (previous version: FILE.bak).";
    QMessageBox::information(this, "trailpatch annotate: help", text);
  }

  void FocusField(QLineEdit* e) {
    if (!e->isEnabled()) return ShowStatus("select a footstep first");
    e->setFocus();
    e->selectAll();
  }

  void JumpTo(QListWidgetItem* item) {
    if (!item) return;
    Show(ctl_.JumpToFootstep(item->data(Qt::UserRole).toInt()));
    image_->setFocus();
  }

  void SyncHere() {
    const AnnotatorChange c = ctl_.SyncHere();
    if (ctl_.video_sync()) {
      QSignalBlocker block(offset_spin_);
      offset_spin_->setValue(ctl_.video_sync()->offset_frames());
    }
    Show(c);
  }

  // ----- Drawing what an action changed ---------------------------------------------------------
  void Show(const AnnotatorChange& c) {
    if (!c.status.empty()) ShowStatus(Q(c.status), c.status_is_error);
    if (!c.save_error.empty())
      QMessageBox::warning(this, "trailpatch annotate: not saved",
                           QString("%1\n\nThe change is kept in memory; the next change retries the save.").arg(Q(c.save_error)));
    if (c.list) list_dirty_ = true;
    if (c.image) ShowFrameImage();
    if (c.video_sync) {
      QSignalBlocker block(follow_box_);
      follow_box_->setChecked(ctl_.video_sync()->follows());
    }
    if (c.video_frame) ShowVideoFrame();
    if (c.video_sync || c.video_frame) UpdateVideoLabel();
    Refresh();
  }

  void ShowFrameImage() {
    if (!ctl_.frame_ok()) {
      image_->SetImage(QImage(), "frame " + QString::number(ctl_.frame()) + " cannot be read:\n" + Q(ctl_.frame_error()));
      return;
    }
    const Frame& f = ctl_.current();
    image_->SetImage(ctl_.ShowsDepth() ? DepthToQImage(f.depth_m) : ToQImage(f.rgb), QString());
  }

  // The preview of footstep f from the controller's cache; a failed fit is said on the status line.
  const FootstepPatch* Preview(const Footstep& f) {
    std::string error;
    const FootstepPatch* p = ctl_.Preview(f, &error);
    if (!error.empty()) ShowStatus(QString("patch preview failed: %1").arg(Q(error)), true);
    return p;
  }

  // Redraws everything from the controller's state.
  void Refresh() {
    const AnnotationEditor& ed = ctl_.session().editor();
    const std::set<int>& errors = ctl_.FootstepsWithErrors();
    const long long frame = ctl_.frame();
    std::vector<ImageView::Marker> markers;
    std::vector<ImageView::Outline> outlines;
    for (const Footstep* f : ed.OnFrame(frame)) {
      const bool dragged = ctl_.IsDragged(f->id);
      const bool selected = f->id == ctl_.selected();
      markers.push_back({dragged ? ctl_.drag_pixel() : f->pixel, f->id, f->foot, selected, errors.count(f->id) > 0});
      if (dragged) continue;  // Refitted on release.
      if (const FootstepPatch* p = Preview(*f))
        if (!p->boundary_px.empty()) outlines.push_back({p->boundary_px, StatusColor(p->fit.status), selected});
    }
    image_->SetOverlays(std::move(markers), std::move(outlines));
    {
      QSignalBlocker block(slider_);
      slider_->setValue(static_cast<int>(frame));
    }
    const Recording& rec = ctl_.recording();
    const double t = rec.size() ? rec.entry(static_cast<size_t>(frame)).timestamp_s : 0;
    const double t0 = rec.size() ? rec.entry(0).timestamp_s : 0;
    frame_label_->setText(QString("frame %1 / %2   t = %3 s (+%4 s)   %5 footsteps here, %6 in total   %7%8")
                              .arg(frame)
                              .arg(ctl_.LastFrame())
                              .arg(Num(t, 3))
                              .arg(Num(t - t0, 3))
                              .arg(ed.OnFrame(frame).size())
                              .arg(ed.footsteps().size())
                              .arg(ctl_.ShowsDepth() ? "depth" : "rgb")
                              .arg(ctl_.current().has_gravity() ? "" : "   (no gravity)"));
    const Footstep* selected = ctl_.SelectedFootstep();
    panel_->Refresh(selected ? Preview(*selected) : nullptr);
    if (list_revision_ != ed.revision() || list_dirty_) RefreshList();
    WriteLayout();
  }

  void RefreshList() {
    list_dirty_ = false;
    list_revision_ = ctl_.session().editor().revision();
    const std::set<int>& errors = ctl_.FootstepsWithErrors();
    QSignalBlocker block(list_);
    list_->clear();
    for (const Footstep& f : ctl_.session().file().footsteps) {
      auto* item = new QListWidgetItem(
          QString("#%1  frame %2  (%3, %4)  %5  %6  pass %7%8")
              .arg(f.id)
              .arg(f.frame)
              .arg(Num(f.pixel.x(), 1), Num(f.pixel.y(), 1), FootName(f.foot), Q(f.subject))
              .arg(f.pass)
              .arg(errors.count(f.id) ? "  [error]" : ""),
          list_);
      item->setData(Qt::UserRole, f.id);
      if (errors.count(f.id)) item->setForeground(QColor(200, 0, 0));
      if (f.id == ctl_.selected()) list_->setCurrentItem(item);
    }
  }

  void ShowVideoFrame() {
    const long long f = ctl_.video_sync()->frame();
    RgbImage img;
    std::string error;
    if (video_->Read(f, &img, &error)) {
      video_view_->setPixmap(QPixmap::fromImage(ToQImage(img)).scaled(video_view_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    } else {
      video_view_->setText(Q(error));
    }
    QSignalBlocker block(video_slider_);
    video_slider_->setValue(static_cast<int>(f));
  }

  void UpdateVideoLabel() {
    const VideoSync& sync = *ctl_.video_sync();
    video_label_->setText(QString("video frame %1 / %2   t = %3 s   %4")
                              .arg(sync.frame())
                              .arg(video_->frame_count() - 1)
                              .arg(Num(sync.frame() / video_->fps(), 3))
                              .arg(sync.follows() ? "following the recording" : "free"));
  }

  // ----- Status and the test hook ------------------------------------------------------------
  void ShowStatus(const QString& s, bool error = false) {
    statusBar()->setStyleSheet(error ? "color: rgb(200, 0, 0); font-weight: bold" : "");
    statusBar()->showMessage(s);
  }

  void ScheduleLayout() {
    if (options_.layout_file.empty()) return;
    QTimer::singleShot(0, this, [this] { WriteLayout(); });
  }

  void WriteLayout() {
    if (options_.layout_file.empty() || !isVisible()) return;
    const QPoint origin = image_->mapToGlobal(QPoint(0, 0));
    const Intrinsics& k = ctl_.recording().intrinsics();
    // The centre of the footstep list's first row on the screen (-1 when the list is empty).
    QPoint first_row(-1, -1);
    if (list_->count() > 0)
      first_row = list_->viewport()->mapToGlobal(list_->visualItemRect(list_->item(0)).center());
    const AnnotationSession& session = ctl_.session();
    const Json j = {{"image_x", origin.x()},
                    {"image_y", origin.y()},
                    {"scale", image_->scale()},
                    {"width", k.width},
                    {"height", k.height},
                    {"frame", ctl_.frame()},
                    {"selected", ctl_.selected()},
                    {"footsteps", session.file().footsteps.size()},
                    {"revision", session.editor().revision()},
                    {"saved", session.saved()},
                    {"video_frame", ctl_.video_sync() ? ctl_.video_sync()->frame() : -1},
                    {"list_first_x", first_row.x()},
                    {"list_first_y", first_row.y()},
                    {"window_id", static_cast<unsigned long long>(winId())}};
    try {
      WriteJsonFile(options_.layout_file, j);
    } catch (const Error& e) {
      ShowStatus(QString("cannot write --layout-out: %1").arg(e.what()), true);
    }
  }

  AnnotatorOptions options_;
  std::unique_ptr<VideoSource> video_;  // Decodes; the controller's VideoSync says which frame.
  AnnotatorController ctl_;
  std::vector<KeyBinding> bindings_;

  ImageView* image_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* frame_label_ = nullptr;
  FootstepPanel* panel_ = nullptr;
  QListWidget* list_ = nullptr;
  bool list_dirty_ = true;
  uint64_t list_revision_ = ~0ull;

  QLabel* video_view_ = nullptr;
  QSlider* video_slider_ = nullptr;
  QLabel* video_label_ = nullptr;
  QDoubleSpinBox* offset_spin_ = nullptr;
  QCheckBox* follow_box_ = nullptr;
};

}  // namespace

int RunAnnotator(const Recording& recording, AnnotationSession* session,
                 const AnnotatorOptions& options) {
  if (recording.size() == 0) ThrowError(recording.path(), "the recording has no frames to annotate");
  ThrowIfInvalid(options, "annotator options");
  // Qt aborts the process when it cannot reach a display; say so as an error instead.
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  const bool headless_platform = platform && std::string(platform) != "xcb" && std::string(platform) != "wayland";
  if (!headless_platform && !std::getenv("WAYLAND_DISPLAY")) {
    if (!std::getenv("DISPLAY"))
      ThrowError("", 0, "DISPLAY", "no display to open the annotator window on (set DISPLAY, or run under xvfb-run)");
    xcb_connection_t* c = xcb_connect(nullptr, nullptr);
    const bool bad = xcb_connection_has_error(c) != 0;
    xcb_disconnect(c);
    if (bad)
      ThrowError("", 0, "DISPLAY", std::string("cannot connect to the X display '") + std::getenv("DISPLAY") + "'");
  }
  static int argc = 1;
  static char name[] = "trailpatch-annotate";
  static char* argv[] = {name, nullptr};
  QApplication app(argc, argv);
  QApplication::setApplicationName("trailpatch annotate");
  AnnotatorWindow window(recording, session, options);
  window.show();
  window.activateWindow();
  return app.exec();
}

}  // namespace trailpatch
