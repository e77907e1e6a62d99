// trailpatch._trailpatch: the library for Python (issue 16). The package's __init__.py
// re-exports everything here; README "Python" is the user's guide.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "trailpatch/util/error.h"

namespace py = pybind11;

PYBIND11_MODULE(_trailpatch, m) {
  m.doc() = "trailpatch: rough-terrain contact patches (Kanoulas & Vona, ICRA 2014) for Python.";
  m.attr("__version__") = TRAILPATCH_VERSION;
  // Bad files and options: the CLI's one-line message ("FILE:LINE: FIELD: what was expected"),
  // as a ValueError so generic handlers catch it too.
  auto& error = py::register_exception<trailpatch::Error>(m, "Error", PyExc_ValueError);
  error.attr("__doc__") =
      "A bad file, option or argument: the CLI's one-line message, 'FILE:LINE: FIELD: what was "
      "expected'. A ValueError. A fit that does not converge is a result (PatchFit.status), "
      "never an Error.";
  trailpatch::python::BindRecording(m);
  trailpatch::python::BindFit(m);
  trailpatch::python::BindPipeline(m);
}
