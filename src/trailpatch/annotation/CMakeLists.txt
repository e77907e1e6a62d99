# Footstep annotations (issue 5): model, validation, undo/redo editing core with autosave, CVAT XML
# and CSV import/export, and the patch fitted at a footstep (steps 11-15, the annotator's preview).
# The annotator's state and actions (AnnotatorController, with its video sync and preview cache) are
# here too, so they are tested without a display. No GUI toolkit here: the annotator window (gui/)
# sits on top and only draws.
trailpatch_add_library(trailpatch_annotation
  SRCS annotation.cc validation.cc editor.cc import.cc cvat.cc
       footstep_csv.cc footstep_patch.cc preview_cache.cc video_sync.cc annotator_controller.cc
       frame_selection.cc
  PUBLIC_DEPS trailpatch_pipeline trailpatch_saliency trailpatch_patch trailpatch_sensor trailpatch_util
              Eigen3::Eigen)
