// mbtopo: C++ core. SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
#include <string>

namespace mbtopo {

// Version of the C++ core; kept equal to the Python package version.
std::string core_version();

}  // namespace mbtopo
