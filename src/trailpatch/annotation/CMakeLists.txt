# Footstep annotations (issue 5): model, validation, undo/redo editing core with autosave, CVAT XML
# and CSV import/export, and the patch fitted at a footstep (steps 11-15, the annotator's preview).
# No GUI toolkit here: the annotator window (gui/) sits on top.
trailpatch_add_library(trailpatch_annotation
  SRCS annotation.cc validation.cc editor.cc import.cc cvat.cc
       footstep_csv.cc footstep_patch.cc
  PUBLIC_DEPS trailpatch_saliency trailpatch_patch trailpatch_sensor trailpatch_util Eigen3::Eigen)
