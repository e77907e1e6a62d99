// The desktop footstep annotator (`trailpatch annotate`, README "The annotate window"), Qt5
// Widgets. Its state and actions are AnnotatorController's (annotation/annotator_controller.h),
// and everything it changes goes through AnnotationSession (annotation/editor.h), which saves
// after every action; this module only draws and forwards events. Nothing below gui/ depends on
// it, and it is the only module that links Qt.
#pragma once

#include "trailpatch/annotation/annotator_controller.h"
#include "trailpatch/annotation/editor.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {

// Opens the window and runs until it is closed (Q, Ctrl+Q or the window's close button). The
// session must already be open (the command has reported any error of the file before).
// Returns the process exit status. Throws Error when there is no display.
int RunAnnotator(const Recording& recording, AnnotationSession* session,
                 const AnnotatorOptions& options);

}  // namespace trailpatch
