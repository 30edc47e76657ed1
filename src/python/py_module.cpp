// The Python module skinspace._skinspace (the package skinspace re-exports it).
#include "core/paths.h"
#include "inverse/inverse_method.h"
#include "py_common.h"

PYBIND11_MODULE(_skinspace, m) {
    namespace py = pybind11;
    m.doc() = "skinspace: biophysical skin parameters <-> RGB albedo <-> spectral reflectance (380-1000 nm).\n"
              "Arrays are numpy; colours are linear Rec.709 (D65) unless a function says otherwise.";
    m.attr("__version__") = skinspace::version_string();
    m.def("data_dir", &skinspace::root_dir, "The folder holding the shipped config/ and lut/ (see $SKINSPACE_ROOT).");
    m.def("default_table_path", &skinspace::default_table_path, "Path of the shipped default table.");
    m.def("inverse_methods", [] { return skinspace::inverse_method_names(); },
          "The inverse methods, comma-separated (cache, flann, mlp).");
    skinspace::python::bind_table(m);
    skinspace::python::bind_images(m);
}
