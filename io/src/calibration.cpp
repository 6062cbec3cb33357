#include "auv/io/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include <yaml-cpp/yaml.h>

#include "auv/io/config.hpp"
#include "auv/io/read_number.hpp"

namespace auv::io {

// ------------------------------------------------------------------------------------- loading

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// "within [500, 2500] µs" / "> 0 µs/s": what a field's range allows.
std::string allowed(const io::Field& f) {
  const io::Range& r = f.range;
  std::string s;
  if (std::isfinite(r.lo) && std::isfinite(r.hi))
    s = std::string("within ") + (r.lo_open ? "(" : "[") + number_text(r.lo) + ", " + number_text(r.hi) +
        (r.hi_open ? ")" : "]");
  else if (std::isfinite(r.lo))
    s = (r.lo_open ? "> " : ">= ") + number_text(r.lo);
  else
    s = (r.hi_open ? "< " : "<= ") + number_text(r.hi);
  return *f.unit ? s + " " + f.unit : s;
}

/// Reads the keys of one thruster's field list from a YAML mapping, over the values it holds.
class FieldReader {
 public:
  FieldReader(const YAML::Node& map, std::string file, std::string path)
      : map_(map), file_(std::move(file)), path_(std::move(path)) {}

  template <class T>
  void field(const io::Field& f, T& out) {
    known_.insert(f.key);
    const YAML::Node n = map_[f.key];
    if (!n) return;
    const std::string k = path_ + "." + f.key;
    if (n.IsNull()) fail(k, "has no value (a key needs one; is the file cut short?)");
    read(n, k, f, out);
  }

  /// Refuses keys the field list does not have (a typo is an error, not a silent default).
  void refuse_unknown(const std::set<std::string>& also_allowed = {}) const {
    for (const auto& kv : map_) {
      const std::string key = kv.first.Scalar();
      if (!known_.count(key) && !also_allowed.count(key)) fail(path_ + "." + key, "unknown key");
    }
  }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw io::ConfigError(file_, key, reason);
  }

  double number(const YAML::Node& n, const std::string& k) const { return io::read_number(n, file_, k); }
  void read(const YAML::Node& n, const std::string& k, const io::Field& f, double& out) const {
    const double v = number(n, k);
    if (!f.range.contains(v)) fail(k, "must be " + allowed(f) + ", got " + number_text(v));
    out = v;
  }
  void read(const YAML::Node& n, const std::string& k, const io::Field&, bool& out) const {
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(k, "expected true or false");
    }
  }
  /// A list of [thrust N, pulse width µs] points, each with an optional third value, the rpm:
  /// every point of the list has one or none has.
  void read(const YAML::Node& n, const std::string& k, const io::Field&, Curve& out) const {
    if (!n.IsSequence()) fail(k, "expected a list of [thrust N, pulse width µs] points");
    if (n.size() > kMaxCurvePoints) fail(k, "too many points (at most " + std::to_string(kMaxCurvePoints) + ")");
    Curve c;
    c.has_rpm = n.size() > 0 && n[0].IsSequence() && n[0].size() == 3;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string ki = k + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || (n[i].size() != 2 && n[i].size() != 3))
        fail(ki, "expected [thrust N, pulse width µs] or [thrust N, pulse width µs, rpm]");
      if (n[i].size() != (c.has_rpm ? 3u : 2u))
        fail(ki, c.has_rpm ? "expected [thrust N, pulse width µs, rpm] like " + k + "[0] (rpm: every point or none)"
                           : "expected [thrust N, pulse width µs] like " + k + "[0] (rpm: every point or none)");
      c.points[i] = {number(n[i][0], ki), number(n[i][1], ki), c.has_rpm ? number(n[i][2], ki) : 0.0};
    }
    c.size = n.size();
    out = c;
  }

  YAML::Node map_;
  std::string file_, path_;
  std::set<std::string> known_;
};

void check_side(const Curve& curve, double sign, const ThrusterCalibration& c, const std::string& file,
                const std::string& key) {
  const char* way = sign > 0 ? "rise" : "fall";
  if (curve.size == 0) throw io::ConfigError(file, key, "needs at least one point");
  const double edge = c.neutral_us + sign * c.dead_band_us;
  for (std::size_t i = 0; i < curve.size; ++i) {
    const std::string ki = key + "[" + std::to_string(i) + "]";
    const CurvePoint& p = curve.points[i];
    if (!(sign * p.thrust_n > 0.0))
      throw io::ConfigError(file, ki, std::string("thrust must be ") + (sign > 0 ? "> 0" : "< 0") + " N, got " +
                                          number_text(p.thrust_n));
    if (!(sign * (p.pwm_us - edge) > 0.0))
      throw io::ConfigError(file, ki, std::string("pulse width must be ") + (sign > 0 ? "above" : "below") +
                                          " the dead band's edge " + number_text(edge) + " µs, got " +
                                          number_text(p.pwm_us));
    if (i == 0) continue;
    const CurvePoint& q = curve.points[i - 1];
    if (!(sign * (p.thrust_n - q.thrust_n) > 0.0))
      throw io::ConfigError(file, ki, std::string("thrust must ") + way + " from point to point (got " +
                                          number_text(p.thrust_n) + " N after " + number_text(q.thrust_n) + ")");
    if (!(sign * (p.pwm_us - q.pwm_us) > 0.0))
      throw io::ConfigError(file, ki, std::string("pulse width must ") + way + " from point to point (got " +
                                          number_text(p.pwm_us) + " µs after " + number_text(q.pwm_us) + ")");
  }
  if (!curve.has_rpm) return;
  double prev = 0.0;  // the rpm column starts at (0 N, 0 rpm) and moves away from 0 with the thrust
  for (std::size_t i = 0; i < curve.size; ++i) {
    const double rpm = curve.points[i].rpm;
    if (!(sign * (rpm - prev) > 0.0))
      throw io::ConfigError(file, key + "[" + std::to_string(i) + "]",
                            std::string("rpm must ") + way + " from 0 and from point to point (got " + number_text(rpm) +
                                " after " + number_text(prev) + ")");
    prev = rpm;
  }
}

Calibration load_document(const YAML::Node& doc, const std::string& file) {
  if (!doc.IsMap()) throw io::ConfigError(file, "(top level)", "expected a mapping with thruster: and thrusters:");
  for (const auto& kv : doc) {
    const std::string key = kv.first.Scalar();
    if (key != "thruster" && key != "thrusters") throw io::ConfigError(file, key, "unknown key");
  }
  const YAML::Node base = doc["thruster"];
  if (!base) throw io::ConfigError(file, "thruster", "missing: every thruster's calibration");
  if (!base.IsMap()) throw io::ConfigError(file, "thruster", "expected a mapping of keys to values");
  ThrusterCalibration common;
  FieldReader reader(base, file, "thruster");
  visit_fields(reader, common);
  reader.refuse_unknown();
  validate(common, file, "thruster");

  Calibration cal;
  cal.source = file;
  cal.thrusters.fill(common);
  const YAML::Node list = doc["thrusters"];
  if (!list) return cal;
  if (!list.IsSequence()) throw io::ConfigError(file, "thrusters", "expected a list of {id: 1..8, keys that differ}");
  std::set<int> seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "thrusters[" + std::to_string(i) + "]";
    const YAML::Node entry = list[i];
    if (!entry.IsMap()) throw io::ConfigError(file, key, "expected a mapping with id: and the keys that differ");
    const YAML::Node id_node = entry["id"];
    if (!id_node) throw io::ConfigError(file, key + ".id", "missing: the thruster's number (1.." + std::to_string(kThrusters) + ")");
    int id = 0;
    try {
      id = id_node.as<int>();
    } catch (const YAML::Exception&) {
      id = 0;
    }
    if (id < 1 || id > kThrusters)
      throw io::ConfigError(file, key + ".id", "must be a whole number within [1, " + std::to_string(kThrusters) +
                                                   "], got '" + (id_node.IsScalar() ? id_node.Scalar() : "?") + "'");
    if (!seen.insert(id).second) throw io::ConfigError(file, key + ".id", "thruster " + std::to_string(id) + " is given twice");
    ThrusterCalibration& t = cal.thrusters[static_cast<std::size_t>(id - 1)];
    FieldReader over(entry, file, key);
    visit_fields(over, t);
    over.refuse_unknown({"id"});
    validate(t, file, key);
  }
  return cal;
}

}  // namespace

void validate(const ThrusterCalibration& c, const std::string& file, const std::string& key) {
  const double low_edge = c.neutral_us - c.dead_band_us, high_edge = c.neutral_us + c.dead_band_us;
  if (!(c.min_us < low_edge))
    throw io::ConfigError(file, key + ".min_us", "must be below neutral_us − dead_band_us = " + number_text(low_edge) +
                                                     " µs, got " + number_text(c.min_us));
  if (!(c.max_us > high_edge))
    throw io::ConfigError(file, key + ".max_us", "must be above neutral_us + dead_band_us = " + number_text(high_edge) +
                                                     " µs, got " + number_text(c.max_us));
  check_side(c.forward, 1.0, c, file, key + ".forward");
  check_side(c.reverse, -1.0, c, file, key + ".reverse");
  // The rpm column is all points or none: the curve that has one, alone, is the odd one out.
  if (c.forward.has_rpm != c.reverse.has_rpm) {
    const bool fwd = c.forward.has_rpm;
    throw io::ConfigError(file, key + (fwd ? ".forward[0]" : ".reverse[0]"),
                          std::string("expected [thrust N, pulse width µs] as in ") + key +
                              (fwd ? ".reverse" : ".forward") +
                              ", or an rpm on every point of both curves (rpm: every point or none)");
  }
}

Calibration load_calibration_from_string(const std::string& yaml, const std::string& file) {
  return load_document(io::load_yaml_string(yaml, file), file);
}

Calibration load_calibration(const std::string& path) { return load_document(io::load_yaml_file(path), path); }

}  // namespace auv::io
