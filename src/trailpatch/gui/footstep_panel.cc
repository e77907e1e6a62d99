#include "trailpatch/gui/footstep_panel.h"

#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>

#include <utility>

#include "trailpatch/gui/image_view.h"

namespace trailpatch {
namespace {

QString Num(double v, int digits) { return QString::number(v, 'f', digits); }
QString Q(const std::string& s) { return QString::fromStdString(s); }
int FootIndex(Foot f) { return f == Foot::kLeft ? 0 : f == Foot::kRight ? 1 : 2; }

}  // namespace

QString PatchText(const FootstepPatch* p) {
  if (!p) return "-";
  const PatchFit& fit = p->fit;
  QString s = QString("<span style='color:%1'><b>%2</b></span>")
                  .arg(StatusColor(fit.status).name(), FitStatusName(fit.status));
  if (!p->has_seed) return s + "<br>" + Q(p->note).toHtmlEscaped();
  s += QString(" (%1 points)").arg(p->neighbourhood_points);
  if (!p->boundary_px.empty()) {
    s += QString("<br>kmin %1 /m, kmax %2 /m").arg(Num(fit.patch.kmin(), 2), Num(fit.patch.kmax(), 2));
    s += QString("<br>residual %1 mm, coverage %2%").arg(Num(1000 * fit.residual_rms_m, 2), Num(100 * fit.coverage, 0));
  }
  s += QString("<br>DoNG %1, DoN %2")
           .arg(p->has_patch_dong ? Num(p->patch_dong_deg, 1) + "&deg;" : QString("n/a"),
                p->has_don ? Num(p->don_deg, 1) + "&deg;" : QString("n/a"));
  if (!p->note.empty()) s += "<br><i>" + Q(p->note).toHtmlEscaped() + "</i>";
  return s;
}

FootstepPanel::FootstepPanel(AnnotatorController* controller,
                             std::function<void(const AnnotatorChange&)> show,
                             std::function<void()> done, QWidget* parent)
    : QGroupBox("Footstep (selected, or defaults for new ones)", parent), ctl_(controller) {
  auto* form = new QFormLayout(this);
  selected_label_ = new QLabel("none selected", this);
  form->addRow("footstep", selected_label_);
  foot_box_ = new QComboBox(this);
  foot_box_->addItems({"left", "right", "unknown"});
  foot_box_->setCurrentIndex(2);
  foot_box_->setFocusPolicy(Qt::ClickFocus);
  form->addRow("foot (L/R)", foot_box_);
  subject_edit_ = new QLineEdit(Q(ctl_->default_subject()), this);
  form->addRow("subject (S, Shift+S)", subject_edit_);
  trail_edit_ = new QLineEdit(Q(ctl_->default_trail()), this);
  form->addRow("trail (T)", trail_edit_);
  pass_spin_ = new QSpinBox(this);
  pass_spin_->setRange(0, 1000000);
  pass_spin_->setValue(ctl_->default_pass());
  pass_spin_->setFocusPolicy(Qt::ClickFocus);
  form->addRow("pass (P, Shift+P)", pass_spin_);
  note_edit_ = new QLineEdit(this);
  form->addRow("note (E)", note_edit_);
  patch_label_ = new QLabel(this);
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
  messages_label_ = new QLabel(this);
  messages_label_->setWordWrap(true);
  form->addRow("checks", messages_label_);

  QObject::connect(foot_box_, QOverload<int>::of(&QComboBox::activated), this, [this, show, done](int i) {
    show(ctl_->SetFoot(i == 0 ? Foot::kLeft : i == 1 ? Foot::kRight : Foot::kUnknown));
    done();
  });
  QObject::connect(subject_edit_, &QLineEdit::editingFinished, this,
                   [this, show] { show(ctl_->SetSubject(subject_edit_->text().toStdString())); });
  QObject::connect(trail_edit_, &QLineEdit::editingFinished, this,
                   [this, show] { show(ctl_->SetTrail(trail_edit_->text().toStdString())); });
  QObject::connect(note_edit_, &QLineEdit::editingFinished, this,
                   [this, show] { show(ctl_->SetNote(note_edit_->text().toStdString())); });
  for (QLineEdit* e : {subject_edit_, trail_edit_, note_edit_})
    QObject::connect(e, &QLineEdit::returnPressed, this, done);
  QObject::connect(pass_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this,
                   [this, show](int v) { show(ctl_->SetPass(v)); });
}

void FootstepPanel::StepPass(int d) { pass_spin_->setValue(pass_spin_->value() + d); }

void FootstepPanel::Refresh(const FootstepPatch* preview) {
  const Footstep* s = ctl_->SelectedFootstep();
  QSignalBlocker b1(foot_box_), b2(subject_edit_), b3(trail_edit_), b4(pass_spin_), b5(note_edit_);
  // A field being typed in keeps what is typed.
  const auto set_text = [](QLineEdit* e, const std::string& v) {
    if (!e->hasFocus()) e->setText(Q(v));
  };
  foot_box_->setCurrentIndex(FootIndex(s ? s->foot : ctl_->default_foot()));
  set_text(subject_edit_, s ? s->subject : ctl_->default_subject());
  set_text(trail_edit_, s ? s->trail : ctl_->default_trail());
  pass_spin_->setValue(s ? s->pass : ctl_->default_pass());
  note_edit_->setEnabled(s != nullptr);
  if (!s) {
    selected_label_->setText("none selected (values below apply to new footsteps)");
    note_edit_->clear();
    patch_label_->setText("-");
    messages_label_->setText("-");
    return;
  }
  QString text = QString("#%1, frame %2, pixel (%3, %4)").arg(s->id).arg(s->frame).arg(Num(s->pixel.x(), 1), Num(s->pixel.y(), 1));
  if (s->video) text += QString("<br>video %1 frame %2").arg(Q(s->video->file).toHtmlEscaped()).arg(s->video->frame);
  selected_label_->setText(text);
  set_text(note_edit_, s->note);
  patch_label_->setText(PatchText(preview));
  QString msgs;
  for (const ValidationMessage& m : ctl_->SelectedChecks()) msgs += Q(m.ToString("")) + "\n";
  messages_label_->setText(msgs.isEmpty() ? "ok" : msgs.trimmed());
}

}  // namespace trailpatch
