# Report pictures (issue 6: the paper's Fig. 6 histograms and a 3D frame with its patches).
# OpenCV draws the histograms; VTK renders the scene off-screen. Debian 12's VTK 9.1 has only the
# X11/GLX OpenGL2 backend, so the scene needs an X display (xvfb-run -a on headless machines);
# scene.cc opens it itself through Xlib so a missing display is an Error, not VTK's abort().
find_package(VTK 9 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel RenderingCore RenderingOpenGL2)
find_package(X11 REQUIRED)

trailpatch_add_library(trailpatch_report
  SRCS figure_text.cc figures.cc scene.cc scene_mesh.cc
  PUBLIC_DEPS trailpatch_patch trailpatch_sensor trailpatch_stats
  PRIVATE_DEPS opencv_core opencv_imgproc ${VTK_LIBRARIES} X11::X11)
# Registers the OpenGL2 implementations (vtkRenderWindow -> vtkXOpenGLRenderWindow, ...) through
# the object factory of every translation unit of the target that includes VTK headers.
vtk_module_autoinit(TARGETS trailpatch_report MODULES ${VTK_LIBRARIES})
