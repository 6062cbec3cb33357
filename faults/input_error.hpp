#pragma once
/// A command-line value auv-faults refuses: names the option, so the user knows what to fix.
#include <stdexcept>
#include <string>

namespace auv::faults {

/// Bad command-line input ("--OPTION: REASON"); main logs it and exits 2 before publishing anything.
class InputError : public std::runtime_error {
 public:
  /// option as typed on the command line (e.g. "--thruster"), reason in plain words.
  InputError(std::string option, std::string reason)
      : std::runtime_error(option + ": " + reason), option_(std::move(option)), reason_(std::move(reason)) {}
  /// The option at fault.
  const std::string& option() const { return option_; }
  /// Why its value was refused.
  const std::string& reason() const { return reason_; }

 private:
  std::string option_, reason_;
};

}  // namespace auv::faults
