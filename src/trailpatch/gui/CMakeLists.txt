# The desktop annotator window (issue 5): Qt5 Widgets on top of annotation/ (the editing core,
# which has no Qt, and AnnotatorController there holds the state and actions: this module only
# draws and forwards events). The subject video is decoded with OpenCV videoio. Nothing depends on
# this.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
find_library(TRAILPATCH_XCB_LIBRARY xcb REQUIRED)
trailpatch_add_library(trailpatch_gui
  SRCS annotator.cc footstep_panel.cc image_view.cc video_source.cc
  PUBLIC_DEPS trailpatch_annotation
  PRIVATE_DEPS Qt5::Widgets opencv_core opencv_imgproc opencv_videoio ${TRAILPATCH_XCB_LIBRARY})
