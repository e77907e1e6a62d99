// The pieces of the `trailpatch._trailpatch` extension; module.cc calls each Bind*.
#pragma once

#include <pybind11/pybind11.h>

namespace trailpatch::python {

void BindRecording(pybind11::module_& m);  // open_recording, Recording, Frame.
void BindFit(pybind11::module_& m);        // FitOptions, KinectNoiseModel, PatchFit, fit_patch.
void BindPipeline(pybind11::module_& m);   // PipelineOptions, FrameResult, process_frame, read_auto.

}  // namespace trailpatch::python
