// Exceptions thrown by lbmcore. Messages name the quantity, its value and the limit it broke.
#pragma once

#include <stdexcept>
#include <string>

namespace runout::lbm {

/// A parameter (or combination of parameters) outside what the chosen operator supports.
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The run went unstable: NaN/Inf density or a lattice velocity over the limit.
class InstabilityError : public std::runtime_error {
 public:
  InstabilityError(const std::string& what, long step, int i, int j, double value)
      : std::runtime_error(what), step_(step), i_(i), j_(j), value_(value) {}
  long step() const { return step_; }
  int i() const { return i_; }
  int j() const { return j_; }
  double value() const { return value_; }

 private:
  long step_;
  int i_;
  int j_;
  double value_;
};

/// File I/O (checkpoint, VTK) failures; the message names the path.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace runout::lbm
