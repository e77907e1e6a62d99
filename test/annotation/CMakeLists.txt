# Footstep annotation (issue 5): the editing core, validation, import/export, the patch preview,
# the annotator's controller (its actions, video sync and preview cache without a display),
# the kill -9 test and, under Xvfb driven by xdotool, the annotator window itself.
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
find_package(Qt5 5.15 REQUIRED COMPONENTS Gui)

# The analytic test scene (recording + subject video) shared by the tests and the fixtures.
add_library(trailpatch_annotation_test_scene STATIC test_scene.cc)
target_link_libraries(trailpatch_annotation_test_scene PUBLIC trailpatch_sensor
  PRIVATE opencv_core opencv_imgproc opencv_videoio)
target_include_directories(trailpatch_annotation_test_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
trailpatch_set_warnings(trailpatch_annotation_test_scene)

# Helpers the tests start as processes.
add_executable(annotation_edit_driver annotation_edit_driver.cc)
target_link_libraries(annotation_edit_driver PRIVATE trailpatch_annotation)
add_executable(annotation_fixture annotation_fixture.cc)
target_link_libraries(annotation_fixture PRIVATE trailpatch_annotation_test_scene)
add_executable(x11_screenshot x11_screenshot.cc)
target_link_libraries(x11_screenshot PRIVATE Qt5::Gui)
foreach(t annotation_edit_driver annotation_fixture x11_screenshot)
  trailpatch_set_warnings(${t})
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test)
endforeach()

trailpatch_add_test(annotation_test
  SRCS annotation_file_test.cc editor_test.cc validation_test.cc xml_test.cc import_export_test.cc
       footstep_patch_test.cc kill9_test.cc annotator_controller_test.cc frame_selection_test.cc
       import_finish_test.cc
  DEPS trailpatch_annotation trailpatch_annotation_test_scene)
target_compile_definitions(annotation_test PRIVATE
  ANNOTATION_EDIT_DRIVER="$<TARGET_FILE:annotation_edit_driver>")
add_dependencies(annotation_test annotation_edit_driver)

trailpatch_add_test(cli_annotation_test
  SRCS cli_annotation_test.cc
  DEPS trailpatch_annotation trailpatch_annotation_test_scene)
add_dependencies(cli_annotation_test trailpatch)

# The GUI for real: Xvfb + xdotool clicks and keys, the saved file checked, a screenshot kept.
add_test(NAME annotation_gui
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/annotate_gui_test.sh
          $<TARGET_FILE:trailpatch> $<TARGET_FILE:annotation_fixture> $<TARGET_FILE:x11_screenshot>
          ${PROJECT_BINARY_DIR}/test-artifacts)
set_tests_properties(annotation_gui PROPERTIES TIMEOUT 180
  ATTACHED_FILES_ON_FAIL ${PROJECT_BINARY_DIR}/test-artifacts/annotate_gui/failure.png
  ATTACHED_FILES ${PROJECT_BINARY_DIR}/test-artifacts/annotate_gui/annotate.png)
