#include "trailpatch/gui/annotator.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QImage>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMainWindow>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTime>
#include <QTimer>
#include <QVBoxLayout>
#include <QWidget>

#include <xcb/xcb.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <set>

#include "trailpatch/annotation/validation.h"
#include "trailpatch/gui/video_source.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

// Screen distance [px] within which a click grabs an existing footstep instead of adding one.
constexpr double kGrabRadiusScreenPx = 8.0;

QImage ToQImage(const RgbImage& img) {
  QImage q(img.width, img.height, QImage::Format_RGB888);
  for (int y = 0; y < img.height; ++y) {
    uchar* row = q.scanLine(y);
    for (int x = 0; x < img.width; ++x) {
      const Rgb8& p = img(x, y);
      row[3 * x] = p.r;
      row[3 * x + 1] = p.g;
      row[3 * x + 2] = p.b;
    }
  }
  return q;
}

// Depth colourised near = warm, far = cool over the frame's 2nd..98th percentile; invalid black.
QImage DepthToQImage(const DepthImage& d) {
  std::vector<float> valid;
  valid.reserve(d.size());
  for (float z : d.data)
    if (std::isfinite(z) && z > 0) valid.push_back(z);
  float lo = 0.5f, hi = 4.0f;
  if (valid.size() > 10) {
    const size_t a = valid.size() * 2 / 100, b = valid.size() * 98 / 100;
    std::nth_element(valid.begin(), valid.begin() + a, valid.end());
    lo = valid[a];
    std::nth_element(valid.begin(), valid.begin() + b, valid.end());
    hi = valid[b];
    if (!(hi > lo)) hi = lo + 0.1f;
  }
  QImage q(d.width, d.height, QImage::Format_RGB888);
  for (int y = 0; y < d.height; ++y) {
    uchar* row = q.scanLine(y);
    for (int x = 0; x < d.width; ++x) {
      const float z = d(x, y);
      QColor c(0, 0, 0);
      if (std::isfinite(z) && z > 0) {
        const double t = std::clamp((z - lo) / (hi - lo), 0.0f, 1.0f);
        c = QColor::fromHsvF(0.66 * t, 0.85, 0.95);
      }
      row[3 * x] = static_cast<uchar>(c.red());
      row[3 * x + 1] = static_cast<uchar>(c.green());
      row[3 * x + 2] = static_cast<uchar>(c.blue());
    }
  }
  return q;
}

// Green for a valid patch; each rejection its own colour (README "The annotate window").
QColor StatusColor(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: return QColor(0, 230, 0);
    case FitStatus::kRejectedCurvature: return QColor(255, 140, 0);
    case FitStatus::kRejectedResidual: return QColor(230, 0, 0);
    case FitStatus::kRejectedCoverage: return QColor(220, 0, 220);
    case FitStatus::kDepthJump: return QColor(0, 120, 255);
    case FitStatus::kNotConverged: return QColor(255, 230, 0);
    default: return QColor(150, 150, 150);
  }
}

QColor FootColor(Foot f) {
  switch (f) {
    case Foot::kLeft: return QColor(0, 220, 255);
    case Foot::kRight: return QColor(255, 60, 160);
    default: return QColor(255, 255, 0);
  }
}

const char* FootLetter(Foot f) { return f == Foot::kLeft ? "L" : f == Foot::kRight ? "R" : "?"; }

QString Num(double v, int digits) { return QString::number(v, 'f', digits); }

// ---------------------------------------------------------------------------------------------
// The recording image at a fixed scale with footsteps and patch outlines drawn over it.
class ImageView : public QWidget {
 public:
  struct Marker {
    Eigen::Vector2d pixel;
    int id = 0;
    Foot foot = Foot::kUnknown;
    bool selected = false;
    bool has_error = false;
  };
  struct Outline {
    std::vector<Eigen::Vector2d> px;
    QColor color;
    bool selected = false;
  };

  std::function<void(Qt::MouseButton, const Eigen::Vector2d&)> on_press;
  std::function<void(const Eigen::Vector2d&)> on_move;
  std::function<void(Qt::MouseButton, const Eigen::Vector2d&)> on_release;

  ImageView(int width, int height, double scale, QWidget* parent)
      : QWidget(parent), width_(width), height_(height), scale_(scale) {
    setFixedSize(static_cast<int>(std::lround(width * scale)),
                 static_cast<int>(std::lround(height * scale)));
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    setCursor(Qt::CrossCursor);
  }

  void SetImage(const QImage& image, const QString& message) {
    image_ = image;
    message_ = message;
    update();
  }
  void SetOverlays(std::vector<Marker> markers, std::vector<Outline> outlines) {
    markers_ = std::move(markers);
    outlines_ = std::move(outlines);
    update();
  }
  double scale() const { return scale_; }

  // Widget position (Qt gives the pointer's screen pixel; its centre is x + 0.5) to image pixel
  // coordinates with pixel centres at integers: u = (x + 0.5) / s - 0.5 (at s = 1, u = x).
  Eigen::Vector2d ToPixel(const QPointF& p) const {
    return {(p.x() + 0.5) / scale_ - 0.5, (p.y() + 0.5) / scale_ - 0.5};
  }
  QPointF ToWidget(const Eigen::Vector2d& u) const {
    return {(u.x() + 0.5) * scale_ - 0.5, (u.y() + 0.5) * scale_ - 0.5};
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    if (!image_.isNull()) p.drawImage(QRectF(0, 0, width_ * scale_, height_ * scale_), image_);
    if (!message_.isEmpty()) {
      p.setPen(Qt::white);
      p.drawText(rect().adjusted(10, 10, -10, -10), Qt::AlignCenter | Qt::TextWordWrap, message_);
    }
    p.setRenderHint(QPainter::Antialiasing, true);
    for (const Outline& o : outlines_) {
      if (o.px.size() < 2) continue;
      QPainterPath path(ToWidget(o.px[0]));
      for (size_t i = 1; i < o.px.size(); ++i) path.lineTo(ToWidget(o.px[i]));
      path.closeSubpath();
      p.setPen(QPen(o.color, o.selected ? 2.5 : 1.5));
      p.setBrush(Qt::NoBrush);
      p.drawPath(path);
    }
    for (const Marker& m : markers_) {
      const QPointF c = ToWidget(m.pixel);
      const QColor col = FootColor(m.foot);
      p.setPen(QPen(Qt::black, 3));
      p.drawEllipse(c, 6, 6);
      p.setPen(QPen(m.selected ? Qt::white : col, m.selected ? 2.5 : 1.5));
      p.drawEllipse(c, 6, 6);
      p.drawLine(c + QPointF(-9, 0), c + QPointF(-3, 0));
      p.drawLine(c + QPointF(3, 0), c + QPointF(9, 0));
      p.drawLine(c + QPointF(0, -9), c + QPointF(0, -3));
      p.drawLine(c + QPointF(0, 3), c + QPointF(0, 9));
      const QString label = QString("#%1 %2%3").arg(m.id).arg(FootLetter(m.foot)).arg(m.has_error ? " !" : "");
      p.setPen(Qt::black);
      p.drawText(c + QPointF(11, -7), label);
      p.setPen(m.has_error ? QColor(255, 80, 80) : col);
      p.drawText(c + QPointF(10, -8), label);
    }
  }
  void mousePressEvent(QMouseEvent* e) override {
    setFocus();
    if (on_press) on_press(e->button(), ToPixel(e->localPos()));
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    if (on_move && (e->buttons() & Qt::LeftButton)) on_move(ToPixel(e->localPos()));
  }
  void mouseReleaseEvent(QMouseEvent* e) override {
    if (on_release) on_release(e->button(), ToPixel(e->localPos()));
  }

 private:
  int width_, height_;
  double scale_;
  QImage image_;
  QString message_;
  std::vector<Marker> markers_;
  std::vector<Outline> outlines_;
};

// ---------------------------------------------------------------------------------------------
struct KeyBinding {
  QKeySequence keys;
  const char* help;
  std::function<void()> run;
};

class AnnotatorWindow : public QMainWindow {
 public:
  AnnotatorWindow(const Recording& recording, AnnotationSession* session,
                  const AnnotatorOptions& options)
      : recording_(recording), session_(session), options_(options) {
    default_subject_ = QString::fromStdString(options.subject);
    default_trail_ = QString::fromStdString(options.trail);
    default_pass_ = options.pass;
    depth_view_ = options.depth_view;
    video_offset_ = options.video_offset_frames;
    video_follows_ = options.video_follows;
    for (const auto& s : options.subjects)
      if (!s.empty()) subjects_.push_back(QString::fromStdString(s));
    for (const Footstep& f : session_->file().footsteps) {
      const QString s = QString::fromStdString(f.subject);
      if (!s.isEmpty() && std::find(subjects_.begin(), subjects_.end(), s) == subjects_.end())
        subjects_.push_back(s);
    }
    if (!options.video_path.empty()) video_ = std::make_unique<VideoSource>(options.video_path);
    BuildUi();
    BuildKeys();
    if (video_) ShowVideoFrame(0);
    image_->setFocus();  // Keys go to the window's shortcuts, not to a text field.
    long long start = options.start_frame;
    if (start < 0) start = session_->file().footsteps.empty() ? 0 : session_->file().footsteps.front().frame;
    GoToFrame(std::clamp<long long>(start, 0, LastFrame()));
    ValidateAll();
    ShowStatus(QString("%1: %2 footsteps, %3 errors, %4 warnings (H: help)")
                   .arg(QString::fromStdString(session_->path()))
                   .arg(session_->file().footsteps.size())
                   .arg(initial_errors_)
                   .arg(initial_warnings_));
  }

 protected:
  void closeEvent(QCloseEvent* e) override {
    if (!session_->saved()) {
      try {
        session_->Save();
      } catch (const Error& err) {
        const auto answer = QMessageBox::question(
            this, "trailpatch annotate",
            QString("The last change could not be saved:\n%1\n\nQuit anyway and lose it?")
                .arg(err.what()));
        if (answer != QMessageBox::Yes) {
          e->ignore();
          return;
        }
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
  long long LastFrame() const { return static_cast<long long>(recording_.size()) - 1; }

  // ----- UI construction --------------------------------------------------------------------
  void BuildUi() {
    setWindowTitle(QString("trailpatch annotate - %1").arg(QString::fromStdString(session_->path())));
    auto* central = new QWidget(this);
    auto* top = new QHBoxLayout(central);

    auto* left = new QVBoxLayout();
    const Intrinsics& k = recording_.intrinsics();
    image_ = new ImageView(k.width, k.height, options_.scale, central);
    left->addWidget(image_, 0, Qt::AlignLeft | Qt::AlignTop);
    slider_ = new QSlider(Qt::Horizontal, central);
    slider_->setRange(0, static_cast<int>(std::max<long long>(0, LastFrame())));
    slider_->setFocusPolicy(Qt::NoFocus);
    left->addWidget(slider_);
    frame_label_ = new QLabel(central);
    left->addWidget(frame_label_);
    left->addStretch(1);
    top->addLayout(left);

    auto* right = new QVBoxLayout();
    if (video_) right->addWidget(BuildVideoPane(central));
    right->addWidget(BuildFootstepPanel(central));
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

    image_->on_press = [this](Qt::MouseButton b, const Eigen::Vector2d& p) { OnPress(b, p); };
    image_->on_move = [this](const Eigen::Vector2d& p) { OnDrag(p); };
    image_->on_release = [this](Qt::MouseButton b, const Eigen::Vector2d& p) { OnRelease(b, p); };
    QObject::connect(slider_, &QSlider::valueChanged, this, [this](int v) {
      if (v != current_frame_) GoToFrame(v);
    });
    QObject::connect(list_, &QListWidget::itemClicked, this, [this](QListWidgetItem* it) { JumpTo(it); });
    QObject::connect(list_, &QListWidget::itemActivated, this, [this](QListWidgetItem* it) { JumpTo(it); });
  }

  QWidget* BuildFootstepPanel(QWidget* parent) {
    auto* box = new QGroupBox("Footstep (selected, or defaults for new ones)", parent);
    auto* form = new QFormLayout(box);
    selected_label_ = new QLabel("none selected", box);
    form->addRow("footstep", selected_label_);
    foot_box_ = new QComboBox(box);
    foot_box_->addItems({"left", "right", "unknown"});
    foot_box_->setCurrentIndex(2);
    foot_box_->setFocusPolicy(Qt::ClickFocus);
    form->addRow("foot (L/R)", foot_box_);
    subject_edit_ = new QLineEdit(default_subject_, box);
    form->addRow("subject (S, Shift+S)", subject_edit_);
    trail_edit_ = new QLineEdit(default_trail_, box);
    form->addRow("trail (T)", trail_edit_);
    pass_spin_ = new QSpinBox(box);
    pass_spin_->setRange(0, 1000000);
    pass_spin_->setValue(default_pass_);
    pass_spin_->setFocusPolicy(Qt::ClickFocus);
    form->addRow("pass (P, Shift+P)", pass_spin_);
    note_edit_ = new QLineEdit(box);
    form->addRow("note (E)", note_edit_);
    patch_label_ = new QLabel(box);
    patch_label_->setWordWrap(true);
    patch_label_->setTextFormat(Qt::RichText);
    // Room for the status, kmin / kmax, residual / coverage, DoNG / DoN and a note, so the panel
    // (and the list below it) keeps its place whether or not a footstep is selected.
    const int line = patch_label_->fontMetrics().lineSpacing();
    patch_label_->setMinimumHeight(5 * line);
    patch_label_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    selected_label_->setMinimumHeight(2 * line);
    selected_label_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    form->addRow("patch", patch_label_);
    messages_label_ = new QLabel(box);
    messages_label_->setWordWrap(true);
    form->addRow("checks", messages_label_);

    QObject::connect(foot_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
      SetFoot(i == 0 ? Foot::kLeft : i == 1 ? Foot::kRight : Foot::kUnknown);
      image_->setFocus();
    });
    QObject::connect(subject_edit_, &QLineEdit::editingFinished, this, [this] {
      SetText(&Footstep::subject, subject_edit_->text(), "subject", &default_subject_);
    });
    QObject::connect(trail_edit_, &QLineEdit::editingFinished, this, [this] {
      SetText(&Footstep::trail, trail_edit_->text(), "trail", &default_trail_);
    });
    QObject::connect(note_edit_, &QLineEdit::editingFinished, this, [this] {
      if (selected_id_ != 0) SetText(&Footstep::note, note_edit_->text(), "note", nullptr);
    });
    for (QLineEdit* e : {subject_edit_, trail_edit_, note_edit_})
      QObject::connect(e, &QLineEdit::returnPressed, this, [this] { image_->setFocus(); });
    QObject::connect(pass_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this,
                     [this](int v) { SetPass(v); });
    return box;
  }

  QWidget* BuildVideoPane(QWidget* parent) {
    auto* box = new QGroupBox(QString("Subject video: %1").arg(QString::fromStdString(video_->path())), parent);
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
    offset_spin_->setValue(video_offset_);
    offset_spin_->setFocusPolicy(Qt::ClickFocus);
    row->addWidget(offset_spin_);
    follow_box_ = new QCheckBox("follow recording (K)", box);
    follow_box_->setChecked(video_follows_);
    follow_box_->setFocusPolicy(Qt::NoFocus);
    row->addWidget(follow_box_);
    auto* sync = new QPushButton("sync here (O)", box);
    sync->setFocusPolicy(Qt::NoFocus);
    row->addWidget(sync);
    v->addLayout(row);

    QObject::connect(video_slider_, &QSlider::valueChanged, this, [this](int f) {
      if (f == video_frame_) return;
      if (video_follows_) follow_box_->setChecked(false);  // Moved by hand: no longer following.
      ShowVideoFrame(f);
    });
    QObject::connect(offset_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
                     [this](double o) {
                       video_offset_ = o;
                       if (video_follows_) FollowVideo();
                       UpdateVideoLabel();
                     });
    QObject::connect(follow_box_, &QCheckBox::toggled, this, [this](bool on) {
      video_follows_ = on;
      if (on) FollowVideo();
      UpdateVideoLabel();
    });
    QObject::connect(sync, &QPushButton::clicked, this, [this] { SyncHere(); });
    return box;
  }

  void BuildKeys() {
    auto step = [this](long long d) { GoToFrame(std::clamp(current_frame_ + d, 0LL, LastFrame())); };
    bindings_ = {
        {QKeySequence(Qt::Key_Right), "next frame", [=] { step(1); }},
        {QKeySequence(Qt::Key_Left), "previous frame", [=] { step(-1); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_Right), "10 frames forward", [=] { step(10); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_Left), "10 frames back", [=] { step(-10); }},
        {QKeySequence(Qt::Key_PageDown), "100 frames forward", [=] { step(100); }},
        {QKeySequence(Qt::Key_PageUp), "100 frames back", [=] { step(-100); }},
        {QKeySequence(Qt::Key_Home), "first frame", [this] { GoToFrame(0); }},
        {QKeySequence(Qt::Key_End), "last frame", [this] { GoToFrame(LastFrame()); }},
        {QKeySequence(Qt::Key_N), "next frame with footsteps", [this] { JumpAnnotated(+1); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_N), "previous frame with footsteps", [this] { JumpAnnotated(-1); }},
        {QKeySequence(Qt::Key_Delete), "delete the selected footstep", [this] { DeleteSelected(); }},
        {QKeySequence(Qt::Key_Backspace), "delete the selected footstep", [this] { DeleteSelected(); }},
        {QKeySequence(Qt::CTRL | Qt::Key_Z), "undo", [this] { UndoRedo(true); }},
        {QKeySequence(Qt::CTRL | Qt::Key_Y), "redo", [this] { UndoRedo(false); }},
        {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), "redo", [this] { UndoRedo(false); }},
        {QKeySequence(Qt::Key_L), "foot: left (selected footstep and new ones)", [this] { SetFoot(Foot::kLeft); }},
        {QKeySequence(Qt::Key_R), "foot: right (selected footstep and new ones)", [this] { SetFoot(Foot::kRight); }},
        {QKeySequence(Qt::Key_U), "foot: unknown", [this] { SetFoot(Foot::kUnknown); }},
        {QKeySequence(Qt::Key_S), "next subject (from --subjects and the file)", [this] { CycleSubject(); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_S), "type a subject", [this] { FocusField(subject_edit_); }},
        {QKeySequence(Qt::Key_T), "type a trail", [this] { FocusField(trail_edit_); }},
        {QKeySequence(Qt::Key_P), "pass + 1", [this] { pass_spin_->setValue(pass_spin_->value() + 1); }},
        {QKeySequence(Qt::SHIFT | Qt::Key_P), "pass - 1", [this] { pass_spin_->setValue(pass_spin_->value() - 1); }},
        {QKeySequence(Qt::Key_E), "type a note for the selected footstep", [this] { FocusField(note_edit_); }},
        {QKeySequence(Qt::Key_D), "show RGB / colourised depth", [this] { ToggleDepth(); }},
        {QKeySequence(Qt::Key_Comma), "video: previous frame", [this] { StepVideo(-1); }},
        {QKeySequence(Qt::Key_Period), "video: next frame", [this] { StepVideo(1); }},
        {QKeySequence(Qt::Key_Less), "video: 10 frames back", [this] { StepVideo(-10); }},
        {QKeySequence(Qt::Key_Greater), "video: 10 frames forward", [this] { StepVideo(10); }},
        {QKeySequence(Qt::Key_K), "video: follow the recording (toggle)", [this] { if (follow_box_) follow_box_->toggle(); }},
        {QKeySequence(Qt::Key_O), "video: sync here (this video frame = this recording frame)", [this] { SyncHere(); }},
        {QKeySequence(Qt::Key_Escape), "deselect, back to the image", [this] { Select(0); image_->setFocus(); }},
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

  // ----- Frames -------------------------------------------------------------------------------
  void GoToFrame(long long f) {
    if (recording_.size() == 0) return;
    f = std::clamp(f, 0LL, LastFrame());
    const bool changed = f != current_frame_;
    current_frame_ = f;
    if (changed || !frame_loaded_) LoadFrame();
    if (selected_id_ != 0) {
      const Footstep* s = session_->editor().Find(selected_id_);
      if (!s || s->frame != current_frame_) selected_id_ = 0;
    }
    {
      QSignalBlocker block(slider_);
      slider_->setValue(static_cast<int>(f));
    }
    if (video_ && video_follows_) FollowVideo();
    Refresh();
  }

  void LoadFrame() {
    frame_loaded_ = true;
    prepared_valid_ = false;
    frame_error_.clear();
    FrameReadResult r = recording_.TryRead(static_cast<size_t>(current_frame_));
    frame_ok_ = r.ok;
    if (r.ok) {
      frame_ = std::move(r.frame);
    } else {
      frame_ = Frame();
      frame_error_ = QString::fromStdString(r.error);
    }
    ShowFrameImage();
  }

  void ShowFrameImage() {
    if (!frame_ok_) {
      image_->SetImage(QImage(), "frame " + QString::number(current_frame_) +
                                     " cannot be read:\n" + frame_error_);
      return;
    }
    const bool depth = depth_view_ || frame_.rgb.empty();
    image_->SetImage(depth ? DepthToQImage(frame_.depth_m) : ToQImage(frame_.rgb), QString());
  }

  void ToggleDepth() {
    depth_view_ = !depth_view_;
    ShowFrameImage();
    Refresh();
  }

  void JumpAnnotated(int direction) {
    long long best = -1;
    for (const Footstep& f : session_->file().footsteps) {
      if (direction > 0 && f.frame > current_frame_ && (best < 0 || f.frame < best)) best = f.frame;
      if (direction < 0 && f.frame < current_frame_ && (best < 0 || f.frame > best)) best = f.frame;
    }
    if (best >= 0) {
      GoToFrame(best);
      const auto here = session_->editor().OnFrame(best);
      if (!here.empty()) Select(here.front()->id);  // Show its patch and checks at once.
    } else {
      ShowStatus(direction > 0 ? "no footsteps after this frame" : "no footsteps before this frame");
    }
  }

  // ----- The live patch preview (steps 11-15 at the footstep) ---------------------------------
  const FootstepPatch* Preview(const Footstep& f) {
    if (!frame_ok_ || f.frame != current_frame_) return nullptr;
    auto it = previews_.find(f.id);
    if (it != previews_.end() && it->second.frame == f.frame && it->second.pixel == f.pixel)
      return &it->second.patch;
    try {
      if (!prepared_valid_) {
        prepared_ = PrepareFrame(frame_, options_.patch);
        prepared_valid_ = true;
      }
      CachedPreview c{f.frame, f.pixel, FitFootstepPatch(prepared_, f.pixel, static_cast<uint64_t>(f.id), options_.patch)};
      return &(previews_[f.id] = std::move(c)).patch;
    } catch (const Error& e) {
      ShowStatus(QString("patch preview failed: %1").arg(e.what()), true);
      return nullptr;
    }
  }

  QString PatchText(const FootstepPatch* p) {
    if (!p) return "-";
    const PatchFit& fit = p->fit;
    QString s = QString("<span style='color:%1'><b>%2</b></span>")
                    .arg(StatusColor(fit.status).name(), FitStatusName(fit.status));
    if (!p->has_seed) return s + "<br>" + QString::fromStdString(p->note).toHtmlEscaped();
    s += QString(" (%1 points)").arg(p->neighbourhood_points);
    if (!p->boundary_px.empty()) {
      s += QString("<br>kmin %1 /m, kmax %2 /m").arg(Num(fit.patch.kmin(), 2), Num(fit.patch.kmax(), 2));
      s += QString("<br>residual %1 mm, coverage %2%").arg(Num(1000 * fit.residual_rms_m, 2), Num(100 * fit.coverage, 0));
    }
    s += QString("<br>DoNG %1, DoN %2")
             .arg(p->has_patch_dong ? Num(p->patch_dong_deg, 1) + "&deg;" : QString("n/a"),
                  p->has_don ? Num(p->don_deg, 1) + "&deg;" : QString("n/a"));
    if (!p->note.empty()) s += "<br><i>" + QString::fromStdString(p->note).toHtmlEscaped() + "</i>";
    return s;
  }

  // ----- Redraw everything from the session ----------------------------------------------------
  void Refresh() {
    const AnnotationEditor& ed = session_->editor();
    std::vector<ImageView::Marker> markers;
    std::vector<ImageView::Outline> outlines;
    for (const Footstep* f : ed.OnFrame(current_frame_)) {
      Footstep shown = *f;
      if (drag_id_ == f->id && dragging_) shown.pixel = drag_pixel_;
      markers.push_back({shown.pixel, f->id, f->foot, f->id == selected_id_, errors_.count(f->id) > 0});
      if (drag_id_ == f->id && dragging_) continue;  // Refitted on release.
      if (const FootstepPatch* p = Preview(*f))
        if (!p->boundary_px.empty())
          outlines.push_back({p->boundary_px, StatusColor(p->fit.status), f->id == selected_id_});
    }
    image_->SetOverlays(std::move(markers), std::move(outlines));

    const double t = recording_.size() ? recording_.entry(static_cast<size_t>(current_frame_)).timestamp_s : 0;
    const double t0 = recording_.size() ? recording_.entry(0).timestamp_s : 0;
    frame_label_->setText(QString("frame %1 / %2   t = %3 s (+%4 s)   %5 footsteps here, %6 in total   %7%8")
                              .arg(current_frame_)
                              .arg(LastFrame())
                              .arg(Num(t, 3))
                              .arg(Num(t - t0, 3))
                              .arg(ed.OnFrame(current_frame_).size())
                              .arg(ed.footsteps().size())
                              .arg(depth_view_ || frame_.rgb.empty() ? "depth" : "rgb")
                              .arg(frame_.has_gravity() ? "" : "   (no gravity)"));
    RefreshPanel();
    if (list_revision_ != ed.revision() || list_dirty_) RefreshList();
    WriteLayout();
  }

  void RefreshPanel() {
    const Footstep* s = selected_id_ ? session_->editor().Find(selected_id_) : nullptr;
    QSignalBlocker b1(foot_box_), b2(subject_edit_), b3(trail_edit_), b4(pass_spin_), b5(note_edit_);
    if (s) {
      QString text = QString("#%1, frame %2, pixel (%3, %4)").arg(s->id).arg(s->frame).arg(Num(s->pixel.x(), 1), Num(s->pixel.y(), 1));
      if (s->video) text += QString("<br>video %1 frame %2").arg(QString::fromStdString(s->video->file).toHtmlEscaped()).arg(s->video->frame);
      selected_label_->setText(text);
      foot_box_->setCurrentIndex(s->foot == Foot::kLeft ? 0 : s->foot == Foot::kRight ? 1 : 2);
      if (!subject_edit_->hasFocus()) subject_edit_->setText(QString::fromStdString(s->subject));
      if (!trail_edit_->hasFocus()) trail_edit_->setText(QString::fromStdString(s->trail));
      pass_spin_->setValue(s->pass);
      if (!note_edit_->hasFocus()) note_edit_->setText(QString::fromStdString(s->note));
      note_edit_->setEnabled(true);
      patch_label_->setText(PatchText(Preview(*s)));
      QString msgs;
      for (const ValidationMessage& m : ValidateFootstep(*s, session_->file().footsteps, recording_,
                                                         frame_ok_ ? &frame_.depth_m : nullptr))
        msgs += QString::fromStdString(m.ToString("")) + "\n";
      messages_label_->setText(msgs.isEmpty() ? "ok" : msgs.trimmed());
    } else {
      selected_label_->setText("none selected (values below apply to new footsteps)");
      foot_box_->setCurrentIndex(default_foot_ == Foot::kLeft ? 0 : default_foot_ == Foot::kRight ? 1 : 2);
      if (!subject_edit_->hasFocus()) subject_edit_->setText(default_subject_);
      if (!trail_edit_->hasFocus()) trail_edit_->setText(default_trail_);
      pass_spin_->setValue(default_pass_);
      note_edit_->clear();
      note_edit_->setEnabled(false);
      patch_label_->setText("-");
      messages_label_->setText("-");
    }
  }

  void RefreshList() {
    list_dirty_ = false;
    list_revision_ = session_->editor().revision();
    // File-level checks without decoding frames (cheap): which footsteps carry errors.
    errors_.clear();
    for (const Footstep& f : session_->file().footsteps)
      for (const ValidationMessage& m : ValidateFootstep(f, session_->file().footsteps, recording_, nullptr))
        if (m.severity == ValidationSeverity::kError) errors_.insert(f.id);
    QSignalBlocker block(list_);
    list_->clear();
    for (const Footstep& f : session_->file().footsteps) {
      auto* item = new QListWidgetItem(
          QString("#%1  frame %2  (%3, %4)  %5  %6  pass %7%8")
              .arg(f.id)
              .arg(f.frame)
              .arg(Num(f.pixel.x(), 1), Num(f.pixel.y(), 1), FootName(f.foot),
                   QString::fromStdString(f.subject))
              .arg(f.pass)
              .arg(errors_.count(f.id) ? "  [error]" : ""),
          list_);
      item->setData(Qt::UserRole, f.id);
      if (errors_.count(f.id)) item->setForeground(QColor(200, 0, 0));
      if (f.id == selected_id_) list_->setCurrentItem(item);
    }
  }

  void JumpTo(QListWidgetItem* item) {
    if (!item) return;
    const Footstep* f = session_->editor().Find(item->data(Qt::UserRole).toInt());
    if (!f) return;
    const int id = f->id;
    GoToFrame(f->frame);
    Select(id);
    image_->setFocus();
  }

  void Select(int id) {
    selected_id_ = id;
    list_dirty_ = true;
    Refresh();
  }

  void ValidateAll() {
    AnnotationValidationOptions o;
    o.check_depth = false;  // Depth is checked per footstep when it is shown; loading stays fast.
    o.hash_mismatch_is_error = false;
    const AnnotationValidationReport r = ValidateAnnotations(session_->file(), recording_, o);
    initial_errors_ = r.errors;
    initial_warnings_ = r.warnings;
  }

  // ----- Edits: every one goes through the session, which saves it -----------------------------
  bool Apply(const std::function<bool()>& edit, const QString& what) {
    bool changed = false;
    try {
      changed = edit();
      if (changed) ShowStatus(QString("%1; saved %2").arg(what, QTime::currentTime().toString("HH:mm:ss")));
    } catch (const Error& e) {
      changed = true;  // Applied in memory, not on disk.
      ShowStatus(QString("NOT SAVED (%1): %2").arg(what, e.what()), true);
      QMessageBox::warning(this, "trailpatch annotate: not saved",
                           QString("%1\n\nThe change is kept in memory; the next change retries the save.").arg(e.what()));
    }
    list_dirty_ = true;
    Refresh();
    return changed;
  }

  Footstep NewFootstep(const Eigen::Vector2d& pixel) const {
    Footstep f;
    f.frame = current_frame_;
    f.timestamp_s = recording_.entry(static_cast<size_t>(current_frame_)).timestamp_s;
    f.pixel = pixel;
    f.subject = default_subject_.toStdString();
    f.trail = default_trail_.toStdString();
    f.pass = default_pass_;
    f.foot = default_foot_;
    if (video_) f.video = VideoRef{options_.video_ref.empty() ? video_->path() : options_.video_ref, video_frame_};
    return f;
  }

  Eigen::Vector2d ClampToImage(const Eigen::Vector2d& p) const {
    const Intrinsics& k = recording_.intrinsics();
    return {std::clamp(p.x(), 0.0, k.width - 1.0), std::clamp(p.y(), 0.0, k.height - 1.0)};
  }

  // Pixels are stored to 0.01 px: the screen gives whole pixels at scale 1 anyway.
  static Eigen::Vector2d Round(const Eigen::Vector2d& p) {
    return {std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100};
  }

  void OnPress(Qt::MouseButton button, const Eigen::Vector2d& pixel) {
    const double grab = kGrabRadiusScreenPx / image_->scale();
    const int near = session_->editor().NearestOnFrame(current_frame_, pixel, grab);
    if (button == Qt::LeftButton) {
      if (near) {
        drag_id_ = near;
        dragging_ = false;
        drag_pixel_ = pixel;
        Select(near);
      } else {
        pending_add_ = true;
      }
    } else if (button == Qt::RightButton && near) {
      Apply([&] { return session_->Remove(near); }, QString("deleted #%1").arg(near));
      if (selected_id_ == near) Select(0);
    }
  }

  void OnDrag(const Eigen::Vector2d& pixel) {
    if (!drag_id_) return;
    const Footstep* f = session_->editor().Find(drag_id_);
    if (!f) return;
    if (!dragging_ && (pixel - f->pixel).norm() * image_->scale() < 2.0) return;  // A click, not a drag.
    dragging_ = true;
    drag_pixel_ = ClampToImage(pixel);
    Refresh();
  }

  void OnRelease(Qt::MouseButton button, const Eigen::Vector2d& pixel) {
    if (button != Qt::LeftButton) return;
    if (drag_id_ && dragging_) {
      const int id = drag_id_;
      const Eigen::Vector2d to = Round(ClampToImage(pixel));
      drag_id_ = 0;
      dragging_ = false;
      Apply([&] { return session_->Move(id, to); },
            QString("moved #%1 to (%2, %3)").arg(id).arg(Num(to.x(), 1), Num(to.y(), 1)));
    } else if (pending_add_) {
      const Eigen::Vector2d at = Round(ClampToImage(pixel));
      int id = 0;
      Apply([&] {
        id = session_->Add(NewFootstep(at));
        return true;
      }, QString("added footstep at (%1, %2)").arg(Num(at.x(), 1), Num(at.y(), 1)));
      if (id == 0) id = session_->editor().next_id() - 1;
      Select(id);
    }
    drag_id_ = 0;
    dragging_ = false;
    pending_add_ = false;
  }

  void DeleteSelected() {
    if (!selected_id_) return ShowStatus("nothing selected to delete");
    const int id = selected_id_;
    selected_id_ = 0;
    Apply([&] { return session_->Remove(id); }, QString("deleted #%1").arg(id));
  }

  void UndoRedo(bool undo) {
    const Edit* e = undo ? session_->editor().NextUndo() : session_->editor().NextRedo();
    if (!e) return ShowStatus(undo ? "nothing to undo" : "nothing to redo");
    const QString what = QString("%1 %2 #%3").arg(undo ? "undid" : "redid", QString::fromStdString(e->label)).arg(e->id);
    const int id = e->id;
    // Show where the change happened: the footstep's frame after the undo / redo.
    const std::optional<Footstep> target = undo ? e->before : e->after;
    const std::optional<Footstep> other = undo ? e->after : e->before;
    Apply([&] { return undo ? session_->Undo() : session_->Redo(); }, what);
    const long long frame = target ? target->frame : other ? other->frame : current_frame_;
    GoToFrame(frame);
    Select(session_->editor().Find(id) ? id : 0);
  }

  void SetFoot(Foot foot) {
    default_foot_ = foot;
    const Footstep* s = selected_id_ ? session_->editor().Find(selected_id_) : nullptr;
    if (s && s->foot != foot) {
      Footstep f = *s;
      f.foot = foot;
      Apply([&] { return session_->Replace(f, "foot"); }, QString("#%1 foot %2").arg(f.id).arg(FootName(foot)));
    } else {
      ShowStatus(QString("foot for new footsteps: %1").arg(FootName(foot)));
      Refresh();
    }
  }

  // Text fields: the selected footstep (one action) and the default for new ones.
  void SetText(std::string Footstep::*field, const QString& value, const char* label, QString* default_value) {
    if (default_value) *default_value = value;
    const Footstep* s = selected_id_ ? session_->editor().Find(selected_id_) : nullptr;
    if (!s || (*s).*field == value.toStdString()) return;
    Footstep f = *s;
    f.*field = value.toStdString();
    Apply([&] { return session_->Replace(f, label); }, QString("#%1 %2 \"%3\"").arg(f.id).arg(label, value));
  }

  void SetPass(int pass) {
    default_pass_ = pass;
    const Footstep* s = selected_id_ ? session_->editor().Find(selected_id_) : nullptr;
    if (!s || s->pass == pass) return;
    Footstep f = *s;
    f.pass = pass;
    Apply([&] { return session_->Replace(f, "pass"); }, QString("#%1 pass %2").arg(f.id).arg(pass));
  }

  void CycleSubject() {
    if (subjects_.empty()) return ShowStatus("no subjects known: type one (Shift+S) or pass --subjects");
    const QString current = subject_edit_->text();
    auto it = std::find(subjects_.begin(), subjects_.end(), current);
    const QString next = (it == subjects_.end() || it + 1 == subjects_.end()) ? subjects_.front() : *(it + 1);
    subject_edit_->setText(next);
    SetText(&Footstep::subject, next, "subject", &default_subject_);
    ShowStatus("subject: " + next);
    Refresh();
  }

  void FocusField(QLineEdit* e) {
    if (!e->isEnabled()) return ShowStatus("select a footstep first");
    e->setFocus();
    e->selectAll();
  }

  // ----- The subject video ----------------------------------------------------------------------
  double RecordingSeconds() const {
    return recording_.entry(static_cast<size_t>(current_frame_)).timestamp_s - recording_.entry(0).timestamp_s;
  }
  void FollowVideo() { ShowVideoFrame(std::llround(video_offset_ + RecordingSeconds() * video_->fps())); }
  void SyncHere() {
    if (!video_) return;
    video_offset_ = video_frame_ - RecordingSeconds() * video_->fps();
    QSignalBlocker block(offset_spin_);
    offset_spin_->setValue(video_offset_);
    ShowStatus(QString("video frame %1 = recording frame %2 (offset %3)").arg(video_frame_).arg(current_frame_).arg(Num(video_offset_, 1)));
    UpdateVideoLabel();
  }
  void StepVideo(long long d) {
    if (!video_) return;
    if (video_follows_) follow_box_->setChecked(false);  // Stepping on its own unlocks it.
    ShowVideoFrame(video_frame_ + d);
  }
  void ShowVideoFrame(long long f) {
    if (!video_) return;
    f = std::clamp(f, 0LL, video_->frame_count() - 1);
    video_frame_ = f;
    RgbImage img;
    std::string error;
    if (video_->Read(f, &img, &error)) {
      video_view_->setPixmap(QPixmap::fromImage(ToQImage(img)).scaled(video_view_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    } else {
      video_view_->setText(QString::fromStdString(error));
    }
    QSignalBlocker block(video_slider_);
    video_slider_->setValue(static_cast<int>(f));
    UpdateVideoLabel();
  }
  void UpdateVideoLabel() {
    if (!video_) return;
    video_label_->setText(QString("video frame %1 / %2   t = %3 s   %4")
                              .arg(video_frame_)
                              .arg(video_->frame_count() - 1)
                              .arg(Num(video_frame_ / video_->fps(), 3))
                              .arg(video_follows_ ? "following the recording" : "free"));
    WriteLayout();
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
    const Intrinsics& k = recording_.intrinsics();
    // The centre of the footstep list's first row on the screen (-1 when the list is empty).
    QPoint first_row(-1, -1);
    if (list_->count() > 0)
      first_row = list_->viewport()->mapToGlobal(list_->visualItemRect(list_->item(0)).center());
    const Json j = {{"image_x", origin.x()},
                    {"image_y", origin.y()},
                    {"scale", image_->scale()},
                    {"width", k.width},
                    {"height", k.height},
                    {"frame", current_frame_},
                    {"selected", selected_id_},
                    {"footsteps", session_->file().footsteps.size()},
                    {"revision", session_->editor().revision()},
                    {"saved", session_->saved()},
                    {"video_frame", video_ ? video_frame_ : -1},
                    {"list_first_x", first_row.x()},
                    {"list_first_y", first_row.y()},
                    {"window_id", static_cast<unsigned long long>(winId())}};
    try {
      WriteJsonFile(options_.layout_file, j);
    } catch (const Error& e) {
      ShowStatus(QString("cannot write --layout-out: %1").arg(e.what()), true);
    }
  }

  struct CachedPreview {
    long long frame = -1;
    Eigen::Vector2d pixel;
    FootstepPatch patch;
  };

  const Recording& recording_;
  AnnotationSession* session_;
  AnnotatorOptions options_;
  std::vector<KeyBinding> bindings_;

  ImageView* image_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* frame_label_ = nullptr;
  QLabel* selected_label_ = nullptr;
  QComboBox* foot_box_ = nullptr;
  QLineEdit* subject_edit_ = nullptr;
  QLineEdit* trail_edit_ = nullptr;
  QSpinBox* pass_spin_ = nullptr;
  QLineEdit* note_edit_ = nullptr;
  QLabel* patch_label_ = nullptr;
  QLabel* messages_label_ = nullptr;
  QListWidget* list_ = nullptr;
  bool list_dirty_ = true;
  uint64_t list_revision_ = ~0ull;
  std::set<int> errors_;

  long long current_frame_ = -1;
  bool frame_loaded_ = false;
  bool frame_ok_ = false;
  QString frame_error_;
  Frame frame_;
  bool prepared_valid_ = false;
  PreparedFrame prepared_;
  std::map<int, CachedPreview> previews_;
  bool depth_view_ = false;

  int selected_id_ = 0;
  int drag_id_ = 0;
  bool dragging_ = false;
  bool pending_add_ = false;
  Eigen::Vector2d drag_pixel_ = Eigen::Vector2d::Zero();

  QString default_subject_, default_trail_;
  int default_pass_ = 1;
  Foot default_foot_ = Foot::kUnknown;
  std::vector<QString> subjects_;
  int initial_errors_ = 0, initial_warnings_ = 0;

  std::unique_ptr<VideoSource> video_;
  QLabel* video_view_ = nullptr;
  QSlider* video_slider_ = nullptr;
  QLabel* video_label_ = nullptr;
  QDoubleSpinBox* offset_spin_ = nullptr;
  QCheckBox* follow_box_ = nullptr;
  long long video_frame_ = 0;
  double video_offset_ = 0;
  bool video_follows_ = false;
};

}  // namespace

bool AnnotatorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(scale >= 0.25 && scale <= 8)) return fail("scale must be in [0.25, 8]");
  if (pass < 0) return fail("pass must be >= 0");
  if (!std::isfinite(video_offset_frames)) return fail("video_offset_frames must be finite");
  std::string p;
  if (!patch.Check(&p)) return fail("patch preview: " + p);
  return true;
}

int RunAnnotator(const Recording& recording, AnnotationSession* session,
                 const AnnotatorOptions& options) {
  if (recording.size() == 0) ThrowError(recording.path(), "the recording has no frames to annotate");
  std::string why;
  if (!options.Check(&why)) ThrowError("", 0, "annotator options", why);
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
