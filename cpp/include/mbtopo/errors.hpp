// SPDX-License-Identifier: GPL-3.0-or-later
// The C++ side of mbtopo's exception hierarchy. The bindings translate each class, in one
// place (cpp/bindings/module.cpp), into its Python counterpart in mbtopo.errors.
#pragma once
#include <stdexcept>
#include <string>

namespace mbtopo {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct GeometryError : Error {
  using Error::Error;
};
struct TopologyError : Error {
  using Error::Error;
};
struct MedialAxisError : Error {
  using Error::Error;
};
// Raised when a caller breaks the flat-array contract (shape, range); a bug, not bad user input.
struct ContractError : Error {
  using Error::Error;
};

}  // namespace mbtopo
