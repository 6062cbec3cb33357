#include "auv/io/config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "auv/core/rigid_body.hpp"

#ifndef AUV_SCENARIO_DIR
#define AUV_SCENARIO_DIR "deploy/scenarios"
#endif

namespace auv::io {
namespace {

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

/// Reads one YAML mapping, remembering which keys were read so unknown ones are refused.
class Section {
 public:
  Section(YAML::Node node, std::string path, std::string file)
      : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(path_, "expected a mapping of keys to values");
  }

  bool has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw ConfigError(file_, key.empty() ? "(top level)" : key, reason);
  }

  double to_number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(key, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  void num(const char* key, double& out) {
    if (!take(key)) return;
    out = to_number(node_[key], join(path_, key));
  }

  void integer(const char* key, int& out) {
    if (!take(key)) return;
    const std::string k = join(path_, key);
    const double v = to_number(node_[key], k);
    if (v != std::floor(v) || std::abs(v) > 2e9) fail(k, "expected a whole number");
    out = static_cast<int>(v);
  }

  void seed(const char* key, std::uint64_t& out) {
    if (!take(key)) return;
    const std::string k = join(path_, key);
    try {
      out = node_[key].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(k, "expected a non-negative whole number");
    }
  }

  void boolean(const char* key, bool& out) {
    if (!take(key)) return;
    try {
      out = node_[key].as<bool>();
    } catch (const YAML::Exception&) {
      fail(join(path_, key), "expected true or false");
    }
  }

  void text(const char* key, std::string& out) {
    if (!take(key)) return;
    if (!node_[key].IsScalar()) fail(join(path_, key), "expected a string");
    out = node_[key].Scalar();
  }

  template <int N>
  void vec(const char* key, Eigen::Matrix<double, N, 1>& out) {
    if (!take(key)) return;
    const std::string k = join(path_, key);
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N))
      fail(k, "expected a list of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i)
      out(i) = to_number(n[static_cast<std::size_t>(i)], k + "[" + std::to_string(i) + "]");
  }

  template <std::size_t N>
  void arr(const char* key, std::array<double, N>& out) {
    Eigen::Matrix<double, static_cast<int>(N), 1> v;
    for (std::size_t i = 0; i < N; ++i) v(static_cast<int>(i)) = out[i];
    vec<static_cast<int>(N)>(key, v);
    for (std::size_t i = 0; i < N; ++i) out[i] = v(static_cast<int>(i));
  }

  Section sub(const char* key) {
    take(key);
    return Section(has(key) ? node_[key] : YAML::Node(), join(path_, key), file_);
  }

  YAML::Node raw(const char* key) {
    take(key);
    return has(key) ? node_[key] : YAML::Node();
  }

  /// Refuses keys that were never read (typos would otherwise be silently ignored).
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!read_.count(k)) fail(join(path_, k), "unknown key");
    }
  }

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  bool take(const char* key) {
    read_.insert(key);
    return has(key);
  }
  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::set<std::string> read_;
};

ControllerMode parse_mode(const std::string& s, const Section& sec, const std::string& key) {
  if (s == "apism") return ControllerMode::kApism;
  if (s == "apism-paper") return ControllerMode::kApismPaper;
  sec.fail(key, "unknown controller mode '" + s + "' (expected apism or apism-paper)");
}

AllocationStrategy parse_allocation(const std::string& s, const Section& sec, const std::string& key) {
  if (s == "pseudo_inverse") return AllocationStrategy::kPseudoInverse;
  if (s == "minmax") return AllocationStrategy::kMinMax;
  sec.fail(key, "unknown allocation '" + s + "' (expected pseudo_inverse or minmax)");
}

void parse_document(const YAML::Node& root, const std::string& file, RunConfig& rc) {
  ScenarioConfig& c = rc.scenario;
  Section top(root, "", file);
  top.text("scenario", c.name);
  top.num("duration_s", c.duration_s);
  {
    Section s = top.sub("rates");
    s.num("controller_hz", c.controller_rate_hz);
    s.num("plant_hz", c.plant_rate_hz);
    s.finish();
  }
  {
    Section s = top.sub("vehicle");
    OdinHull& h = c.vehicle;
    s.num("mass_kg", h.mass_kg);
    s.num("radius_m", h.radius_m);
    s.num("cg_below_centre_m", h.cg_below_centre_m);
    s.num("water_density", h.water_density);
    s.num("vehicle_density", h.vehicle_density);
    s.num("gravity_mps2", h.gravity_mps2);
    s.num("dt1", h.lin_quad_damping);
    s.num("dt2", h.lin_damping);
    s.num("d1", h.ang_quad_damping);
    s.num("d2", h.ang_damping);
    s.finish();
  }
  {
    Section s = top.sub("thrusters");
    s.num("umax_n", c.thrusters.umax_n);
    s.num("vertical_radius_m", c.thrusters.vertical_radius_m);
    s.num("horizontal_radius_m", c.thrusters.horizontal_radius_m);
    s.finish();
  }
  {
    Section s = top.sub("plant");
    s.num("mass_scale", c.plant.scaling.mass);
    s.num("inertia_scale", c.plant.scaling.inertia);
    s.num("damping_scale", c.plant.scaling.damping);
    Section d = s.sub("disturbance");
    d.vec("amplitude", c.plant.disturbance.amplitude);
    d.vec("omega_radps", c.plant.disturbance.omega);
    d.vec("phase_rad", c.plant.disturbance.phase);
    d.finish();
    Section i = s.sub("initial");
    i.vec("eta", c.plant.initial.eta);
    i.vec("nu", c.plant.initial.nu);
    i.finish();
    s.finish();
  }
  {
    Section s = top.sub("controller");
    ApismParams& p = c.controller;
    std::string mode = to_string(p.mode), alloc = to_string(c.allocation);
    s.text("mode", mode);
    p.mode = parse_mode(mode, s, join(s.path(), "mode"));
    s.text("allocation", alloc);
    c.allocation = parse_allocation(alloc, s, join(s.path(), "allocation"));
    s.vec("k1", p.k1);
    s.vec("k2", p.k2);
    s.vec("k3", p.k3);
    s.arr("alpha", p.alpha);
    s.vec("ks", p.ks);
    s.num("boundary_layer", p.boundary_layer);
    s.num("leakage", p.leakage);
    s.num("min_width", p.min_width);
    s.seed("seed", p.seed);
    s.num("initial_weight_max", p.initial_weight_max);
    s.boolean("active_allocation", p.active_allocation);
    s.num("estimator_time_constant_s", p.estimator_time_constant_s);
    s.finish();
  }
  {
    Section s = top.sub("reference");
    std::string kind = c.reference.kind == ReferenceKind::kHelix ? "helix" : "setpoint";
    s.text("kind", kind);
    if (kind == "helix") c.reference.kind = ReferenceKind::kHelix;
    else if (kind == "setpoint") c.reference.kind = ReferenceKind::kSetpoint;
    else s.fail(join(s.path(), "kind"), "unknown reference '" + kind + "' (expected helix or setpoint)");
    Section h = s.sub("helix");
    HelixParams& hp = c.reference.helix;
    h.num("radius_m", hp.radius_m);
    h.num("omega_radps", hp.omega_radps);
    h.num("z0_m", hp.z0_m);
    h.num("climb_mps", hp.climb_mps);
    h.num("pitch_rad", hp.pitch_rad);
    h.num("yaw0_rad", hp.yaw0_rad);
    h.finish();
    s.vec("setpoint", c.reference.setpoint);
    s.finish();
  }
  {
    const YAML::Node faults = top.raw("faults");
    if (faults && !faults.IsNull()) {
      if (!faults.IsSequence()) top.fail("faults", "expected a list of fault events");
      c.faults.clear();
      for (std::size_t i = 0; i < faults.size(); ++i) {
        const std::string key = "faults[" + std::to_string(i) + "]";
        const FaultEvent e = parse_fault_event(faults[i], file, key);
        if (!c.faults.add(e)) top.fail(key, "too many fault events (at most " + std::to_string(kMaxFaultEvents) + ")");
      }
    }
  }
  {
    Section s = top.sub("metrics");
    s.num("epsilon", c.metrics.epsilon);
    s.num("yaw_rate_band", c.metrics.yaw_rate_band);
    s.num("settle_hold_s", c.metrics.settle_hold_s);
    s.finish();
  }
  {
    Section s = top.sub("stack");
    StackParams& k = rc.stack;
    s.integer("vehicle_id", k.vehicle_id);
    s.num("state_rate_hz", k.state_rate_hz);
    s.num("command_timeout_s", k.command_timeout_s);
    s.num("state_max_age_s", k.state_max_age_s);
    s.integer("missing_state_periods", k.missing_state_periods);
    s.num("liveliness_lease_s", k.liveliness_lease_s);
    s.num("deadline_periods", k.deadline_periods);
    s.num("lockstep_timeout_s", k.lockstep_timeout_s);
    s.num("alarm_position_error_m", k.alarm_position_error_m);
    s.num("alarm_saturation_fraction", k.alarm_saturation_fraction);
    s.num("health_rate_hz", k.health_rate_hz);
    s.finish();
  }
  top.finish();
}

void require(bool ok, const std::string& file, const std::string& key, const std::string& reason) {
  if (!ok) throw ConfigError(file, key, reason);
}

template <int N>
void require_positive(const Eigen::Matrix<double, N, 1>& v, const std::string& file, const std::string& key) {
  for (int i = 0; i < N; ++i)
    require(v(i) > 0.0, file, key + "[" + std::to_string(i) + "]", "must be > 0");
}

std::string fmt_double(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key, std::string reason)
    : std::runtime_error(file + ": " + key + ": " + reason),
      file_(std::move(file)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

FaultKind parse_fault_kind(const std::string& s, const std::string& file, const std::string& key) {
  if (s == "effectiveness") return FaultKind::kEffectiveness;
  if (s == "bias") return FaultKind::kBias;
  if (s == "stuck") return FaultKind::kStuck;
  if (s == "dead") return FaultKind::kDead;
  if (s == "intermittent") return FaultKind::kIntermittent;
  throw ConfigError(file, key, "unknown fault kind '" + s + "' (expected effectiveness, bias, stuck, dead or intermittent)");
}

FaultEvent parse_fault_event(const YAML::Node& node, const std::string& file, const std::string& key) {
  Section s(node, key, file);
  if (!node || !node.IsMap()) s.fail(key, "expected a mapping (thruster, kind, value, start_s, …)");
  FaultEvent e;
  require(s.has("kind"), file, join(key, "kind"), "missing (effectiveness, bias, stuck, dead or intermittent)");
  require(s.has("start_s"), file, join(key, "start_s"), "missing: when the fault begins (s)");
  std::string kind;
  s.text("kind", kind);
  e.kind = parse_fault_kind(kind, file, join(key, "kind"));
  std::string thr = "all";
  require(s.has("thruster"), file, join(key, "thruster"), "missing: 1..8 or 'all'");
  if (s.has("thruster") && node["thruster"].IsScalar() && node["thruster"].Scalar() == "all") {
    s.text("thruster", thr);
    e.thruster = kAllThrusters;
  } else {
    s.integer("thruster", e.thruster);
    require(e.thruster >= 1 && e.thruster <= kThrusters, file, join(key, "thruster"),
            "unknown thruster id " + std::to_string(e.thruster) + " (expected 1..8 or 'all')");
  }
  if (e.kind == FaultKind::kDead) e.value = 0.0;
  if (e.kind != FaultKind::kDead) {
    require(s.has("value"), file, join(key, "value"), "missing: effectiveness (0..1) or thrust (N)");
  }
  s.num("value", e.value);
  s.num("start_s", e.start_s);
  s.num("ramp_s", e.ramp_s);
  s.num("duration_s", e.duration_s);
  s.num("period_s", e.period_s);
  s.boolean("announced", e.announced);
  s.finish();
  const char* why = nullptr;
  if (!fault_event_is_valid(e, &why)) {
    std::string k = key;
    const std::string r = why ? why : "invalid";
    if (r.find("effectiveness") != std::string::npos || r.find("thrust value") != std::string::npos) k = join(key, "value");
    else if (r.find("start") != std::string::npos) k = join(key, "start_s");
    else if (r.find("ramp") != std::string::npos) k = join(key, "ramp_s");
    else if (r.find("duration") != std::string::npos) k = join(key, "duration_s");
    else if (r.find("period") != std::string::npos) k = join(key, "period_s");
    throw ConfigError(file, k, r);
  }
  return e;
}

std::string scenario_directory() {
  if (const char* env = std::getenv("AUV_SCENARIO_DIR"); env && *env) return env;
  return AUV_SCENARIO_DIR;
}

std::string resolve_scenario_path(const std::string& name) {
  namespace fs = std::filesystem;
  auto ends_with = [&](const std::string& suffix) {
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (name.find('/') != std::string::npos || ends_with(".yaml") || ends_with(".yml"))
    return name;
  return (fs::path(scenario_directory()) / (name + ".yaml")).string();
}

void validate(const RunConfig& rc, const std::string& f) {
  const ScenarioConfig& c = rc.scenario;
  require(!c.name.empty(), f, "scenario", "must not be empty");
  require(c.duration_s > 0.0, f, "duration_s", "must be > 0 s");
  require(c.controller_rate_hz > 0.0 && c.controller_rate_hz <= 1000.0, f, "rates.controller_hz",
          "must be within (0, 1000] Hz");
  require(c.plant_rate_hz > 0.0 && c.plant_rate_hz <= 100000.0, f, "rates.plant_hz", "must be within (0, 1e5] Hz");
  const double ratio = c.plant_rate_hz / c.controller_rate_hz;
  require(ratio >= 1.0 && std::abs(ratio - std::round(ratio)) < 1e-9, f, "rates.plant_hz",
          "must be a whole multiple of rates.controller_hz");
  const OdinHull& h = c.vehicle;
  require(h.mass_kg > 0.0, f, "vehicle.mass_kg", "must be > 0 kg");
  require(h.radius_m > 0.0, f, "vehicle.radius_m", "must be > 0 m");
  require(h.water_density > 0.0, f, "vehicle.water_density", "must be > 0 kg/m³");
  require(h.vehicle_density > 0.0, f, "vehicle.vehicle_density", "must be > 0 kg/m³");
  require(h.gravity_mps2 > 0.0, f, "vehicle.gravity_mps2", "must be > 0 m/s²");
  require(h.lin_quad_damping >= 0.0, f, "vehicle.dt1", "must be >= 0");
  require(h.lin_damping >= 0.0, f, "vehicle.dt2", "must be >= 0");
  require(h.ang_quad_damping >= 0.0, f, "vehicle.d1", "must be >= 0");
  require(h.ang_damping >= 0.0, f, "vehicle.d2", "must be >= 0");
  {
    const Mat6 m = mass_matrix(nominal_params(h));
    const bool symmetric = (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * m.cwiseAbs().maxCoeff();
    const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff();
    require(symmetric && min_eig > 0.0, f, "vehicle",
            "the nominal mass matrix is not symmetric positive definite (smallest eigenvalue " + fmt_double(min_eig) +
                "): check mass_kg, radius_m and cg_below_centre_m");
  }
  require(c.thrusters.umax_n > 0.0, f, "thrusters.umax_n", "must be > 0 N");
  require(c.thrusters.vertical_radius_m > 0.0, f, "thrusters.vertical_radius_m", "must be > 0 m");
  require(c.thrusters.horizontal_radius_m > 0.0, f, "thrusters.horizontal_radius_m", "must be > 0 m");
  require(c.plant.scaling.mass > 0.0, f, "plant.mass_scale", "must be > 0");
  require(c.plant.scaling.inertia > 0.0, f, "plant.inertia_scale", "must be > 0");
  require(c.plant.scaling.damping >= 0.0, f, "plant.damping_scale", "must be >= 0");
  {
    // The true plant integrates M⁻¹(…): its scaled M must be positive definite as well.
    const Mat6 m = mass_matrix(scaled_params(nominal_params(h), c.plant.scaling));
    const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff();
    require(min_eig > 0.0, f, "plant",
            "the true plant's mass matrix is not positive definite (smallest eigenvalue " + fmt_double(min_eig) +
                "): check mass_scale and inertia_scale");
  }
  require(std::abs(std::cos(c.plant.initial.eta(4))) >= 1e-3, f, "plant.initial.eta[4]",
          "pitch at ±π/2 makes the kinematics singular");
  const ApismParams& p = c.controller;
  require_positive(p.k1, f, "controller.k1");
  require_positive(p.k2, f, "controller.k2");
  require_positive(p.k3, f, "controller.k3");
  for (int i = 0; i < 6; ++i)
    require(p.k1(i) * p.k1(i) - 4.0 * p.k2(i) >= 0.0, f, "controller.k2[" + std::to_string(i) + "]",
            "k1² − 4·k2 must be >= 0 (got k1=" + fmt_double(p.k1(i)) + ", k2=" + fmt_double(p.k2(i)) + ")");
  for (std::size_t i = 0; i < 5; ++i)
    require(p.alpha[i] > 0.0, f, "controller.alpha[" + std::to_string(i) + "]", "must be > 0");
  require_positive(p.ks, f, "controller.ks");
  require(p.boundary_layer >= 0.0, f, "controller.boundary_layer", "must be >= 0 (0 = off)");
  require(p.leakage >= 0.0, f, "controller.leakage", "must be >= 0 (0 = off)");
  require(p.min_width > 0.0, f, "controller.min_width", "must be > 0");
  require(p.initial_weight_max >= 0.0, f, "controller.initial_weight_max", "must be >= 0");
  require(p.estimator_time_constant_s > 0.0, f, "controller.estimator_time_constant_s", "must be > 0 s");
  require(!(p.active_allocation && p.mode == ControllerMode::kApismPaper), f, "controller.active_allocation",
          "the paper's law is passive FTC: use mode apism for the active allocation");
  require(c.reference.kind != ReferenceKind::kHelix || c.reference.helix.radius_m >= 0.0, f,
          "reference.helix.radius_m", "must be >= 0 m");
  require(std::abs(std::cos(c.reference.helix.pitch_rad)) >= 1e-3, f, "reference.helix.pitch_rad",
          "pitch at ±π/2 makes the kinematics singular");
  require(c.metrics.epsilon > 0.0, f, "metrics.epsilon", "must be > 0");
  require(c.metrics.yaw_rate_band > 0.0, f, "metrics.yaw_rate_band", "must be > 0");
  require(c.metrics.settle_hold_s >= 0.0, f, "metrics.settle_hold_s", "must be >= 0 s");
  const StackParams& k = rc.stack;
  require(k.vehicle_id >= 0, f, "stack.vehicle_id", "must be >= 0");
  require(k.state_rate_hz > 0.0 && k.state_rate_hz <= c.plant_rate_hz, f, "stack.state_rate_hz",
          "must be within (0, rates.plant_hz]");
  require(k.command_timeout_s > 0.0, f, "stack.command_timeout_s", "must be > 0 s");
  require(k.state_max_age_s > 0.0, f, "stack.state_max_age_s", "must be > 0 s");
  require(k.missing_state_periods >= 1, f, "stack.missing_state_periods", "must be >= 1");
  require(k.liveliness_lease_s >= 0.01, f, "stack.liveliness_lease_s", "must be >= 0.01 s");
  require(k.deadline_periods >= 1.0, f, "stack.deadline_periods", "must be >= 1");
  require(k.lockstep_timeout_s > 0.0, f, "stack.lockstep_timeout_s", "must be > 0 s");
  require(k.alarm_position_error_m > 0.0, f, "stack.alarm_position_error_m", "must be > 0 m");
  require(k.alarm_saturation_fraction > 0.0 && k.alarm_saturation_fraction <= 1.0, f,
          "stack.alarm_saturation_fraction", "must be within (0, 1]");
  require(k.health_rate_hz > 0.0, f, "stack.health_rate_hz", "must be > 0 Hz");
}

RunConfig load_run_config_from_string(const std::string& yaml, const std::string& file) {
  RunConfig rc;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  parse_document(root, file, rc);
  validate(rc, file);
  rc.source = file;
  return rc;
}

RunConfig load_run_config(const std::string& name_or_path) {
  const std::string path = resolve_scenario_path(name_or_path);
  std::ifstream in(path);
  if (!in) {
    const bool named = path != name_or_path;
    throw ConfigError(path, "(file)",
                      named ? "no such scenario '" + name_or_path + "' (looked for " + path + ")" : "cannot open file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return load_run_config_from_string(ss.str(), path);
}

namespace {
template <typename V>
void emit_list(YAML::Emitter& e, const char* key, const V& v, int n) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) e << v[i];
  e << YAML::EndSeq;
}
}  // namespace

std::string to_yaml(const RunConfig& rc) {
  const ScenarioConfig& c = rc.scenario;
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Comment("Resolved configuration (every value); loadable with --scenario this-file.yaml");
  e << YAML::BeginMap;
  e << YAML::Key << "scenario" << YAML::Value << c.name;
  e << YAML::Key << "duration_s" << YAML::Value << c.duration_s;
  e << YAML::Key << "rates" << YAML::Value << YAML::BeginMap << YAML::Key << "controller_hz" << YAML::Value
    << c.controller_rate_hz << YAML::Key << "plant_hz" << YAML::Value << c.plant_rate_hz << YAML::EndMap;
  const OdinHull& h = c.vehicle;
  e << YAML::Key << "vehicle" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mass_kg" << YAML::Value << h.mass_kg << YAML::Key << "radius_m" << YAML::Value << h.radius_m;
  e << YAML::Key << "cg_below_centre_m" << YAML::Value << h.cg_below_centre_m;
  e << YAML::Key << "water_density" << YAML::Value << h.water_density;
  e << YAML::Key << "vehicle_density" << YAML::Value << h.vehicle_density;
  e << YAML::Key << "gravity_mps2" << YAML::Value << h.gravity_mps2;
  e << YAML::Key << "dt1" << YAML::Value << h.lin_quad_damping << YAML::Key << "dt2" << YAML::Value << h.lin_damping;
  e << YAML::Key << "d1" << YAML::Value << h.ang_quad_damping << YAML::Key << "d2" << YAML::Value << h.ang_damping;
  e << YAML::EndMap;
  e << YAML::Key << "thrusters" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "umax_n" << YAML::Value << c.thrusters.umax_n;
  e << YAML::Key << "vertical_radius_m" << YAML::Value << c.thrusters.vertical_radius_m;
  e << YAML::Key << "horizontal_radius_m" << YAML::Value << c.thrusters.horizontal_radius_m;
  e << YAML::EndMap;
  e << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mass_scale" << YAML::Value << c.plant.scaling.mass;
  e << YAML::Key << "inertia_scale" << YAML::Value << c.plant.scaling.inertia;
  e << YAML::Key << "damping_scale" << YAML::Value << c.plant.scaling.damping;
  e << YAML::Key << "disturbance" << YAML::Value << YAML::BeginMap;
  emit_list(e, "amplitude", c.plant.disturbance.amplitude, 6);
  emit_list(e, "omega_radps", c.plant.disturbance.omega, 6);
  emit_list(e, "phase_rad", c.plant.disturbance.phase, 6);
  e << YAML::EndMap;
  e << YAML::Key << "initial" << YAML::Value << YAML::BeginMap;
  emit_list(e, "eta", c.plant.initial.eta, 6);
  emit_list(e, "nu", c.plant.initial.nu, 6);
  e << YAML::EndMap << YAML::EndMap;
  const ApismParams& p = c.controller;
  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mode" << YAML::Value << to_string(p.mode);
  e << YAML::Key << "allocation" << YAML::Value << to_string(c.allocation);
  emit_list(e, "k1", p.k1, 6);
  emit_list(e, "k2", p.k2, 6);
  emit_list(e, "k3", p.k3, 6);
  emit_list(e, "alpha", p.alpha, 5);
  emit_list(e, "ks", p.ks, 6);
  e << YAML::Key << "boundary_layer" << YAML::Value << p.boundary_layer;
  e << YAML::Key << "leakage" << YAML::Value << p.leakage;
  e << YAML::Key << "min_width" << YAML::Value << p.min_width;
  e << YAML::Key << "seed" << YAML::Value << p.seed;
  e << YAML::Key << "initial_weight_max" << YAML::Value << p.initial_weight_max;
  e << YAML::Key << "active_allocation" << YAML::Value << p.active_allocation;
  e << YAML::Key << "estimator_time_constant_s" << YAML::Value << p.estimator_time_constant_s;
  e << YAML::EndMap;
  const HelixParams& hp = c.reference.helix;
  e << YAML::Key << "reference" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "kind" << YAML::Value << (c.reference.kind == ReferenceKind::kHelix ? "helix" : "setpoint");
  e << YAML::Key << "helix" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "radius_m" << YAML::Value << hp.radius_m << YAML::Key << "omega_radps" << YAML::Value
    << hp.omega_radps;
  e << YAML::Key << "z0_m" << YAML::Value << hp.z0_m << YAML::Key << "climb_mps" << YAML::Value << hp.climb_mps;
  e << YAML::Key << "pitch_rad" << YAML::Value << hp.pitch_rad << YAML::Key << "yaw0_rad" << YAML::Value
    << hp.yaw0_rad;
  e << YAML::EndMap;
  emit_list(e, "setpoint", c.reference.setpoint, 6);
  e << YAML::EndMap;
  e << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < c.faults.size(); ++i) {
    const FaultEvent& f = c.faults.event(i);
    e << YAML::Flow << YAML::BeginMap;
    if (f.thruster == kAllThrusters) e << YAML::Key << "thruster" << YAML::Value << "all";
    else e << YAML::Key << "thruster" << YAML::Value << f.thruster;
    e << YAML::Key << "kind" << YAML::Value << to_string(f.kind);
    e << YAML::Key << "value" << YAML::Value << f.value << YAML::Key << "start_s" << YAML::Value << f.start_s;
    e << YAML::Key << "ramp_s" << YAML::Value << f.ramp_s << YAML::Key << "duration_s" << YAML::Value
      << f.duration_s;
    e << YAML::Key << "period_s" << YAML::Value << f.period_s << YAML::Key << "announced" << YAML::Value
      << f.announced;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "metrics" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "epsilon" << YAML::Value << c.metrics.epsilon;
  e << YAML::Key << "yaw_rate_band" << YAML::Value << c.metrics.yaw_rate_band;
  e << YAML::Key << "settle_hold_s" << YAML::Value << c.metrics.settle_hold_s;
  e << YAML::EndMap;
  const StackParams& k = rc.stack;
  e << YAML::Key << "stack" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "vehicle_id" << YAML::Value << k.vehicle_id;
  e << YAML::Key << "state_rate_hz" << YAML::Value << k.state_rate_hz;
  e << YAML::Key << "command_timeout_s" << YAML::Value << k.command_timeout_s;
  e << YAML::Key << "state_max_age_s" << YAML::Value << k.state_max_age_s;
  e << YAML::Key << "missing_state_periods" << YAML::Value << k.missing_state_periods;
  e << YAML::Key << "liveliness_lease_s" << YAML::Value << k.liveliness_lease_s;
  e << YAML::Key << "deadline_periods" << YAML::Value << k.deadline_periods;
  e << YAML::Key << "lockstep_timeout_s" << YAML::Value << k.lockstep_timeout_s;
  e << YAML::Key << "alarm_position_error_m" << YAML::Value << k.alarm_position_error_m;
  e << YAML::Key << "alarm_saturation_fraction" << YAML::Value << k.alarm_saturation_fraction;
  e << YAML::Key << "health_rate_hz" << YAML::Value << k.health_rate_hz;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace auv::io
