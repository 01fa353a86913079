// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
#include <pybind11/pybind11.h>

namespace mbtopo {
void bind_info(pybind11::module_& m);
void bind_medial(pybind11::module_& m);
void bind_process(pybind11::module_& m);
void bind_grid(pybind11::module_& m);
}  // namespace mbtopo
