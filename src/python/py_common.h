#pragma once
// Helpers of the Python module: numpy arrays in (checked shapes, float32 C-contiguous: a
// float32 input is used in place, anything else is converted once) and out (written in place).
// Errors: the library's std::invalid_argument / std::runtime_error reach Python as ValueError /
// RuntimeError with the same message (pybind11's translation).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

namespace skinspace::python {

namespace py = pybind11;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// Checks an (N, cols) array (a 1-D array of cols values is one row) and returns N.
inline size_t rows_of(const FloatArray& a, long cols, const char* name) {
    if (a.ndim() == 1 && a.shape(0) == cols) return 1;
    if (a.ndim() != 2 || a.shape(1) != cols)
        throw std::invalid_argument(std::string(name) + " must have shape (N, " + std::to_string(cols) + "), got " +
                                    (a.ndim() == 2 ? "(" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")"
                                                   : std::to_string(a.ndim()) + " dimensions"));
    return size_t(a.shape(0));
}

template <typename T>
py::array_t<T> new_array(size_t n, long cols = 0) {
    if (cols <= 0) return py::array_t<T>({py::ssize_t(n)});
    return py::array_t<T>({py::ssize_t(n), py::ssize_t(cols)});
}

void bind_table(py::module_& m);
void bind_images(py::module_& m);

}  // namespace skinspace::python
