// SPDX-License-Identifier: GPL-3.0-or-later
#include "mbtopo/version.hpp"

namespace mbtopo {

std::string core_version() { return "0.1.0"; }

}  // namespace mbtopo
