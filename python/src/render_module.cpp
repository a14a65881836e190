// sparring._render: an env's world drawn offscreen (EGL) into an RGB array, for
// Gymnasium's render_mode="rgb_array". A module of its own so that the envs' module
// never links GL: it is built only with the client and EGL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <stdexcept>

#include "engine/world.h"
#include "game/client/offscreen.h"

namespace py = pybind11;
using sparring::client::OffscreenView;

PYBIND11_MODULE(_render, m) {
  m.doc() = "Offscreen drawing of a sparring env's world (EGL, Mesa's surfaceless platform)";
  py::class_<OffscreenView>(m, "View")
      .def(py::init<int, int>(), py::arg("width"), py::arg("height"))
      .def_property_readonly("width", &OffscreenView::width)
      .def_property_readonly("height", &OffscreenView::height)
      .def("render", [](OffscreenView& view, const py::capsule& world) {
        if (!world.name() || std::strcmp(world.name(), "sparring.World") != 0)
          throw std::invalid_argument("render() takes an env's world() capsule");
        const auto* w = static_cast<const sparring::World*>(world.get_pointer());
        const std::vector<uint8_t> image = view.render(*w);
        const py::ssize_t h = view.height(), wd = view.width();
        // Explicit strides: pybind11 2.10 with numpy 2 computes them wrongly otherwise.
        py::array_t<uint8_t> out({h, wd, py::ssize_t(3)}, {wd * 3, py::ssize_t(3), py::ssize_t(1)});
        std::memcpy(out.mutable_data(), image.data(), image.size());
        return out;
      }, py::arg("world"), "The world's current state as a (height, width, 3) uint8 array");
}
