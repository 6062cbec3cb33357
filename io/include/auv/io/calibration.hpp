#pragma once
/// Loading a thruster calibration file (bridge/config/t200.yaml): the field list of one thruster's
/// calibration and the loader, which validates like every configuration (file, key, reason).
#include <string>

#include "auv/core/thruster_curve.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::io {

/// The field list of one thruster's calibration: its YAML keys, units and ranges (the loader walks it).
template <class V>
void visit_fields(V& v, ThrusterCalibration& c) {
  v.field(Field{"neutral_us", "µs", within(500, 2500), "pulse width of zero thrust"}, c.neutral_us);
  v.field(Field{"dead_band_us", "µs", within(0, 400), "half-width of the no-thrust band around neutral"},
          c.dead_band_us);
  v.field(Field{"min_us", "µs", within(500, 2500), "lowest pulse width sent"}, c.min_us);
  v.field(Field{"max_us", "µs", within(500, 2500), "highest pulse width sent"}, c.max_us);
  v.field(Field{"slew_us_per_s", "µs/s", positive(1e6), "fastest change of the pulse width"}, c.slew_us_per_s);
  v.field(Field{"reversed", "", any_number(), "mounted backwards: vehicle +N uses the reverse curve"},
          c.reversed);
  v.field(Field{"forward", "[N, µs] or [N, µs, rpm]", any_number(),
                "forward points, thrust, width (and rpm, optional: every point or none) rising"},
          c.forward);
  v.field(Field{"reverse", "[N, µs] or [N, µs, rpm]", any_number(),
                "reverse points, thrust (and rpm) falling below 0, width falling"},
          c.reverse);
}

/// Loads a calibration file: `thruster:` (every thruster) and optional `thrusters:` entries
/// (`id: 1..8` plus any key of `thruster:`) for the ones that differ. Throws ConfigError.
Calibration load_calibration(const std::string& path);

/// The same from YAML text; `file` names it in errors.
Calibration load_calibration_from_string(const std::string& yaml, const std::string& file);

/// Rules between fields of one thruster (key is its YAML path, e.g. "thrusters[2]"); throws
/// ConfigError.
void validate(const ThrusterCalibration& c, const std::string& file, const std::string& key);

}  // namespace auv::io
