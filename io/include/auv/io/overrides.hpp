#pragma once
/// The command-line overrides of a run configuration (--controller, --allocation, --duration,
/// --rate, --active), declared once for every executable that offers some of them. Choices come
/// from the enums' one name table; the values are validated with the whole configuration.
#include <string>

#include <CLI/CLI.hpp>

#include "auv/core/scenario.hpp"
#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"

namespace auv::io {

/// Which overrides an executable offers.
enum OverrideSet : unsigned {
  kOverrideLaw = 1u << 0,         ///< --controller and --allocation
  kOverrideDuration = 1u << 1,    ///< --duration
  kOverrideRate = 1u << 2,        ///< --rate
  kOverrideActive = 1u << 3,      ///< --active
  kOverrideFdi = 1u << 4,         ///< --fdi and --sensor-noise
  kOverrideLag = 1u << 5,         ///< --lag-compensation
  kOverrideAll = 0x3Fu,           ///< every one
};

/// Values given on the command line; empty / 0 / false: keep the configuration's.
struct RunOverrides {
  std::string controller;   ///< controller mode name
  std::string allocation;   ///< allocation strategy name
  double duration_s = 0.0;  ///< simulated seconds
  double rate_hz = 0.0;     ///< controller rate (Hz)
  bool active = false;      ///< active allocation
  bool fdi = false;         ///< fault detection and isolation from motion
  double sensor_noise = -1.0;  ///< σ of the plant's sensor noise; negative: the configuration's
  double lag_compensation_s = 0.0;  ///< the thrusters' calibrated lag to compensate (s); 0: the configuration's

  /// Adds the options in `set` to app.
  void add_to(CLI::App& app, unsigned set) {
    if (set & kOverrideLaw) {
      app.add_option("--controller", controller, "apism (default, with the project's reaching term) | apism-paper | baselines: apism-no-rbf, smc, pid")
          ->check(CLI::IsMember(enum_name_list<ControllerMode>()));
      app.add_option("--allocation", allocation, "pseudo_inverse (the paper's B⁺) | minmax (project) | saturation-aware (project): scaled, prioritized")
          ->check(CLI::IsMember(enum_name_list<AllocationStrategy>()));
    }
    if (set & kOverrideDuration)
      app.add_option("--duration", duration_s, "simulated seconds (default: the scenario's)")->check(cli::positive());
    if (set & kOverrideRate)
      app.add_option("--rate", rate_hz, "controller rate in Hz (default: the scenario's, 100; the plant runs at 1 kHz)")
          ->check(cli::range(1.0, 1000.0));
    if (set & kOverrideActive)
      app.add_flag("--active", active, "[project] active FTC: allocate with (BÊ)⁺, Ê estimated from thruster telemetry");
    if (set & kOverrideFdi) {
      app.add_flag("--fdi", fdi,
                   "[project] estimate each thruster's effectiveness from the motion (null-space dither on); with "
                   "--active the allocation uses it instead of telemetry");
      app.add_option("--sensor-noise", sensor_noise, "[project] σ of the plant's state noise (m, rad, m/s, rad/s)")
          ->check(cli::range(0.0, 1.0));
    }
    if (set & kOverrideLag)
      app.add_option("--lag-compensation", lag_compensation_s,
                     "[project] the thrusters' calibrated lag (s): sets thrusters.lag_s and compensates it "
                     "(controller.lag_compensation)")
          ->check(cli::positive());
  }

  /// Applies the given values to rc and validates the result (ConfigError names the source).
  void apply(RunConfig& rc) const {
    // The names were checked against the same tables when parsed: the lookups cannot miss.
    if (const auto m = enum_value<ControllerMode>(controller)) rc.scenario.controller.mode = *m;
    if (const auto a = enum_value<AllocationStrategy>(allocation)) rc.scenario.allocation = *a;
    if (duration_s > 0.0) rc.scenario.duration_s = duration_s;
    if (rate_hz > 0.0) rc.scenario.controller_rate_hz = rate_hz;
    if (active) rc.scenario.controller.active_allocation = true;
    if (fdi) rc.scenario.fdi.enabled = true;
    if (sensor_noise >= 0.0) rc.scenario.plant.sensor_noise.stddev = sensor_noise;
    if (lag_compensation_s > 0.0) {
      rc.scenario.thrusters.lag_s = lag_compensation_s;
      rc.scenario.controller.lag_compensation.enabled = true;
    }
    validate(rc, rc.source + " (with command-line overrides)");
  }
};

}  // namespace auv::io
