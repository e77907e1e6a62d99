// The annotator's footstep panel (Qt5 Widgets): the selected footstep's fields, its patch
// preview and checks, or, with nothing selected, the defaults for new footsteps. Edits made in
// its fields go to AnnotatorController; the window draws the change they return.
#pragma once

#include <QGroupBox>
#include <QString>

#include <functional>

#include "trailpatch/annotation/annotator_controller.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace trailpatch {

// The preview's text: status (in its colour), points, curvatures, residual, coverage, DoNG /
// DoN and the note; "-" without a patch.
QString PatchText(const FootstepPatch* p);

class FootstepPanel : public QGroupBox {
 public:
  // `show` draws what an edit changed; `done` gives the keys back to the image.
  FootstepPanel(AnnotatorController* controller, std::function<void(const AnnotatorChange&)> show,
                std::function<void()> done, QWidget* parent);

  // Shows the controller's selection (or its defaults); `preview` is the selected footstep's.
  void Refresh(const FootstepPatch* preview);

  QLineEdit* subject_edit() const { return subject_edit_; }
  QLineEdit* trail_edit() const { return trail_edit_; }
  QLineEdit* note_edit() const { return note_edit_; }
  void StepPass(int d);  // P / Shift+P.

 private:
  AnnotatorController* ctl_;
  QLabel* selected_label_ = nullptr;
  QComboBox* foot_box_ = nullptr;
  QLineEdit* subject_edit_ = nullptr;
  QLineEdit* trail_edit_ = nullptr;
  QSpinBox* pass_spin_ = nullptr;
  QLineEdit* note_edit_ = nullptr;
  QLabel* patch_label_ = nullptr;
  QLabel* messages_label_ = nullptr;
};

}  // namespace trailpatch
