#include "auv/io/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>
#include <spdlog/spdlog.h>
#include <yaml-cpp/eventhandler.h>

#include "auv/core/motion_fdi.hpp"
#include "auv/core/rigid_body.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/config_fields.hpp"
#include "auv/io/read_number.hpp"
#include "auv/io/run_folder.hpp"

#ifndef AUV_SCENARIO_DIR
#define AUV_SCENARIO_DIR "deploy/scenarios"
#endif

namespace auv::io {
namespace {

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string index_key(const std::string& key, std::size_t i) { return key + "[" + std::to_string(i) + "]"; }

/// The word a calibration key takes for "no file" (an ideal thrust curve).
constexpr const char* kNoCalibration = "none";

/// What a calibration key says: its file's path, or kNoCalibration.
std::string calibration_text(const std::optional<Calibration>& c) { return c ? c->source : kNoCalibration; }

/// Loads the calibration file a configuration names (relative to the configuration's folder) as an
/// absolute path, so a written configuration finds it from anywhere. Its errors name both files.
Calibration load_named_calibration(const std::string& name, const std::string& file, const std::string& key) {
  namespace fs = std::filesystem;
  fs::path p(name);
  if (p.is_relative()) p = fs::path(file).parent_path() / p;
  std::error_code ec;
  const fs::path full = fs::absolute(p, ec).lexically_normal();
  const std::string path = ec ? p.string() : full.string();
  // A device or a pipe (/dev/zero, /dev/stdin) would be read without end.
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec) && !fs::is_directory(path, ec))
    throw ConfigError(file, key, "calibration " + path + ": not a regular file");
  try {
    return load_calibration(path);
  } catch (const ConfigError& e) {
    throw ConfigError(file, key, std::string("calibration ") + e.what());
  }
}

std::string fmt_double(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

/// The shortest text that reads back as v (whole numbers without an exponent): for people.
std::string short_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buf[32];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// The index of the first byte of s that does not belong to a well-formed UTF-8 sequence
/// (no overlong forms, surrogates or code points above U+10FFFF); npos when s is UTF-8.
std::size_t utf8_error_at(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    std::uint32_t cp = 0, min = 0;
    if (b < 0x80) { ++i; continue; }
    if ((b & 0xe0) == 0xc0) { n = 1; cp = b & 0x1fu; min = 0x80; }
    else if ((b & 0xf0) == 0xe0) { n = 2; cp = b & 0x0fu; min = 0x800; }
    else if ((b & 0xf8) == 0xf0) { n = 3; cp = b & 0x07u; min = 0x10000; }
    else return i;
    if (i + n >= s.size()) return i;  // cut short
    for (std::size_t j = 1; j <= n; ++j) {
      const auto c = static_cast<unsigned char>(s[i + j]);
      if ((c & 0xc0) != 0x80) return i;
      cp = (cp << 6) | (c & 0x3fu);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return i;
    i += n + 1;
  }
  return std::string::npos;
}

/// Where the UTF-8 text s holds its first control character (U+0000-001F or U+007F-009F: tabs and
/// line breaks too), as "byte 14 is U+000D"; empty when it holds none.
std::string control_character_in(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto b = static_cast<unsigned char>(s[i]);
    unsigned code = b;
    if (b == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) <= 0x9f)
      code = static_cast<unsigned char>(s[i + 1]);  // C1: U+0080-009F
    else if (b >= 0x20 && b != 0x7f)
      continue;
    char buf[48];
    std::snprintf(buf, sizeof buf, "byte %zu is U+%04X", i + 1, code);
    return buf;
  }
  return "";
}

/// "> 0", ">= 0", "(0, 86400]", "any": the allowed values of a number.
std::string range_text(const Range& r) {
  const bool low = std::isfinite(r.lo), high = std::isfinite(r.hi);
  if (!low && !high) return "any";
  if (!high) return (r.lo_open ? "> " : ">= ") + short_number(r.lo);
  if (!low) return (r.hi_open ? "< " : "<= ") + short_number(r.hi);
  return (r.lo_open ? "(" : "[") + short_number(r.lo) + ", " + short_number(r.hi) + (r.hi_open ? ")" : "]");
}

/// "a, b or c": the names an enum accepts.
template <class E>
std::string name_list(const char* last_sep) {
  const auto& names = enum_names(E{});
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? last_sep : ", ";
    out += names[i].name;
  }
  return out;
}

template <class E>
E parse_enum(const std::string& s, const std::string& file, const std::string& key, const std::string& what) {
  if (const std::optional<E> v = enum_value<E>(s)) return *v;
  throw ConfigError(file, key, "unknown " + what + " '" + s + "' (expected " + name_list<E>(" or ") + ")");
}

/// Lists of numbers the field lists hold, with their length.
template <class T>
struct NumberList : std::false_type {};
template <int N>
struct NumberList<Eigen::Matrix<double, N, 1>> : std::true_type {
  static constexpr std::size_t kSize = N;
};
template <std::size_t N>
struct NumberList<std::array<double, N>> : std::true_type {
  static constexpr std::size_t kSize = N;
};
template <int N>
double& element(Eigen::Matrix<double, N, 1>& v, std::size_t i) { return v(static_cast<Eigen::Index>(i)); }
template <std::size_t N>
double& element(std::array<double, N>& v, std::size_t i) { return v[i]; }
template <int N>
double element(const Eigen::Matrix<double, N, 1>& v, std::size_t i) { return v(static_cast<Eigen::Index>(i)); }
template <std::size_t N>
double element(const std::array<double, N>& v, std::size_t i) { return v[i]; }

/// The dotted key path a visitor is at.
class KeyPath {
 public:
  std::string at(const char* key) const { return join(path_, key); }
  /// Runs body with `full` as the current path.
  template <class Body>
  void nest(std::string full, Body&& body) {
    std::swap(path_, full);
    body();
    std::swap(path_, full);
  }

 private:
  std::string path_;
};

/// Why x is refused by f's range: "must be within (0, 86400] s, got 1e+308".
std::string out_of_range(const Field& f, double x) {
  const bool interval = std::isfinite(f.range.lo) && std::isfinite(f.range.hi);
  return std::string("must be ") + (interval ? "within " : "") + range_text(f.range) +
         (*f.unit ? std::string(" ") + f.unit : std::string()) +
         (f.word ? std::string(" or ") + f.word : std::string()) + ", got " + fmt_double(x);
}

// ---------------------------------------------------------------- load (YAML → struct), types only

/// Refuses a mapping that names a key twice (yaml-cpp would keep the first silently).
void check_duplicate_keys(const YAML::Node& map, const std::string& path, const std::string& file) {
  std::map<std::string, int> first_line;
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    const int line = kv.first.Mark().line + 1;
    const auto [it, fresh] = first_line.emplace(k, line);
    if (!fresh)
      throw ConfigError(file, join(path, k),
                        "duplicate key (lines " + std::to_string(it->second) + " and " + std::to_string(line) + ")");
  }
}

/// check_duplicate_keys on every mapping of a document, at any depth (scenarios and timelines alike).
/// An alias makes the document a graph, not a tree: one inside its own anchor ("a: &x [b: *x]") is a
/// cycle, and aliases of aliases multiply the nodes reached. So each node is checked once (`seen`,
/// by identity); yaml-cpp's parser already bounds the nesting depth.
void check_duplicate_keys_everywhere(const YAML::Node& node, const std::string& path, const std::string& file,
                                     std::vector<YAML::Node>& seen) {
  if (!node.IsMap() && !node.IsSequence()) return;
  for (const YAML::Node& s : seen)
    if (s.is(node)) return;
  seen.push_back(node);
  if (node.IsMap()) {
    check_duplicate_keys(node, path, file);
    for (const auto& kv : node) check_duplicate_keys_everywhere(kv.second, join(path, kv.first.Scalar()), file, seen);
  } else {
    for (std::size_t i = 0; i < node.size(); ++i)
      check_duplicate_keys_everywhere(node[i], path + "[" + std::to_string(i) + "]", file, seen);
  }
}

void check_duplicate_keys_everywhere(const YAML::Node& root, const std::string& file) {
  std::vector<YAML::Node> seen;
  check_duplicate_keys_everywhere(root, "", file, seen);
}

/// Reads a YAML mapping through a field list. Within each mapping unknown keys are refused first,
/// then missing required keys and values of the wrong type, in list order.
class Loader {
 public:
  explicit Loader(std::string file) : file_(std::move(file)) {}

  template <class Body>
  void map(const YAML::Node& node, const std::string& path, Body&& body) {
    if (!node.IsMap()) fail(path, "expected a mapping of keys to values");
    check_duplicate_keys(node, path, file_);  // also for nodes that did not come through load_yaml_string
    frames_.push_back(Frame{node, path, {}, true});
    body();  // collects the keys the list knows
    const std::set<std::string> known = std::move(frames_.back().known);
    frames_.pop_back();
    for (const auto& kv : node)
      if (!known.count(kv.first.Scalar())) fail(join(path, kv.first.Scalar()), "unknown key");
    frames_.push_back(Frame{node, path, {}, false});
    body();
    frames_.pop_back();
  }

  template <class T>
  void field(const Field& f, T& out) {
    if (collect_key(f.key)) return;
    const std::string k = join(frames_.back().path, f.key);
    const std::optional<YAML::Node> n = value(f.key, k);
    if (n) read(*n, k, f, out);
    else if (f.required && !(excused_ && std::string(excused_) == f.key)) fail(k, std::string("missing: ") + f.doc);
  }

  template <class Body>
  void section(const char* key, const char*, Body&& body) {
    if (collect_key(key)) return;
    const std::string k = join(frames_.back().path, key);
    if (const std::optional<YAML::Node> n = value(key, k)) map(*n, k, body);
  }

  void events(const Field& f, FaultSchedule& schedule) {
    if (collect_key(f.key)) return;
    const std::string k = join(frames_.back().path, f.key);
    const std::optional<YAML::Node> n = value(f.key, k);
    if (!n) return;
    if (!n->IsSequence()) fail(k, "expected a list of fault events");
    schedule.clear();
    for (std::size_t i = 0; i < n->size(); ++i) {
      const std::string ki = index_key(k, i);
      if (!schedule.add(parse_fault_event((*n)[i], file_, ki)))
        fail(ki, "too many fault events (at most " + std::to_string(kMaxFaultEvents) + ")");
    }
  }

  /// Lets one required key be absent (the caller gives it its value).
  void excuse(const char* key) { excused_ = key; }

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw ConfigError(file_, key.empty() ? "(top level)" : key, reason);
  }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::set<std::string> known;
    bool collecting;
  };

  /// In the first pass over a mapping, records that the list knows `key`; true while doing so.
  bool collect_key(const char* key) {
    Frame& fr = frames_.back();
    if (fr.collecting) fr.known.insert(key);
    return fr.collecting;
  }

  /// The value of `key` (full path `full`) in the current mapping; empty when the key is absent.
  std::optional<YAML::Node> value(const char* key, const std::string& full) const {
    const YAML::Node& map = frames_.back().node;
    const YAML::Node n = map[key];
    if (!n) return std::nullopt;
    if (n.IsNull()) fail(full, "has no value (a key needs one; is the file cut short?)");
    return n;
  }

  double number(const YAML::Node& n, const std::string& k, const Field& f) const {
    if (f.word && n.IsScalar() && n.Scalar() == f.word) return f.word_value;
    return read_number(n, file_, k);
  }
  void read(const YAML::Node& n, const std::string& k, const Field& f, double& out) const { out = number(n, k, f); }
  void read(const YAML::Node& n, const std::string& k, const Field& f, int& out) const {
    const double v = number(n, k, f);
    if (v != std::floor(v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(k, "expected a whole number");
    // The word's number itself (thruster 0 for "all") is accepted only as the word.
    if (f.word && n.Scalar() != f.word && !f.range.contains(v)) fail(k, out_of_range(f, v));
    out = static_cast<int>(v);
  }
  void read(const YAML::Node& n, const std::string& k, const Field&, std::uint64_t& out) const {
    try {
      if (!n.IsScalar() || n.Scalar().rfind('-', 0) == 0) throw YAML::Exception(n.Mark(), "negative");
      out = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(k, "expected a non-negative whole number");
    }
  }
  void read(const YAML::Node& n, const std::string& k, const Field&, bool& out) const {
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(k, "expected true or false");
    }
  }
  void read(const YAML::Node& n, const std::string& k, const Field&, std::string& out) const {
    if (!n.IsScalar()) fail(k, "expected a string");
    out = n.Scalar();
  }
  void read(const YAML::Node& n, const std::string& k, const Field&, std::optional<Calibration>& out) const {
    if (!n.IsScalar() || n.Scalar().empty())
      fail(k, std::string("expected a calibration file's path or ") + kNoCalibration);
    if (n.Scalar() == kNoCalibration) out.reset();
    else out = load_named_calibration(n.Scalar(), file_, k);
  }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void read(const YAML::Node& n, const std::string& k, const Field& f, E& out) const {
    if (!n.IsScalar()) fail(k, "expected one of " + name_list<E>(" or "));
    out = parse_enum<E>(n.Scalar(), file_, k, f.key);
  }
  template <class L, std::enable_if_t<NumberList<L>::value, int> = 0>
  void read(const YAML::Node& n, const std::string& k, const Field& f, L& out) const {
    constexpr std::size_t kN = NumberList<L>::kSize;
    if (!n.IsSequence() || n.size() != kN) fail(k, "expected a list of " + std::to_string(kN) + " numbers");
    for (std::size_t i = 0; i < kN; ++i) element(out, i) = number(n[i], index_key(k, i), f);
  }

  std::string file_;
  std::vector<Frame> frames_;
  const char* excused_ = nullptr;
};

// ---------------------------------------------------------------- per-field validation

/// Checks every value against its field's range (also values set after loading, e.g. by a flag).
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  template <class T>
  void field(const Field& f, T& x) {
    const std::string k = path_.at(f.key);
    if constexpr (std::is_same_v<T, double>) {
      number(f, x, k);
    } else if constexpr (std::is_same_v<T, int>) {
      if (!(f.word && x == f.word_value)) number(f, x, k);
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (x.empty()) throw ConfigError(file_, k, "must not be empty");
      // The YAML writer replaces bytes that are not UTF-8 with U+FFFD: such text would not survive
      // a run folder's config.yaml.
      if (const std::size_t bad = utf8_error_at(x); bad != std::string::npos)
        throw ConfigError(file_, k, "must be UTF-8 text (byte " + std::to_string(bad + 1) + " is not)");
      // Nor do control characters: yaml-cpp reads a carriage return ending a file into the text,
      // writes it back bare, and the next read takes it for a line break. A name has no use for them.
      if (const std::string c = control_character_in(x); !c.empty())
        throw ConfigError(file_, k, "must hold no control characters (" + c + ")");
    } else if constexpr (NumberList<T>::value) {
      for (std::size_t i = 0; i < NumberList<T>::kSize; ++i) number(f, element(x, i), index_key(k, i));
    } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
      if (x)  // also a table set after loading: the loader's own rules, each thruster
        for (std::size_t i = 0; i < x->thrusters.size(); ++i) {
          try {
            validate(x->thrusters[i], x->source, index_key("thrusters", i));
          } catch (const ConfigError& e) {
            throw ConfigError(file_, k, std::string("calibration ") + e.what());
          }
        }
    }  // bool, seed and enums: every value their type holds is allowed
  }

  template <class Body>
  void section(const char* key, const char*, Body&& body) {
    path_.nest(path_.at(key), body);
  }

  void events(const Field& f, FaultSchedule& schedule) {
    for (int i = 0; i < schedule.size(); ++i)
      check_fault_event(schedule.event(i), file_, index_key(path_.at(f.key), static_cast<std::size_t>(i)));
  }

  /// One event: its fields' ranges, then the rules that depend on its kind (core's).
  static void check_fault_event(FaultEvent e, const std::string& file, const std::string& key) {
    Checker c(file);
    c.path_.nest(key, [&] { visit_fields(c, e); });
    const char* why = nullptr;
    if (fault_event_is_valid(e, &why)) return;
    const std::string r = why ? why : "invalid";
    std::string k = key;
    if (r.find("effectiveness") != std::string::npos || r.find("thrust value") != std::string::npos)
      k = join(key, "value");
    else if (r.find("period") != std::string::npos)
      k = join(key, "period_s");
    throw ConfigError(file, k, r);
  }

 private:
  void number(const Field& f, double x, const std::string& k) const {
    if (!std::isfinite(x)) throw ConfigError(file_, k, "must be a finite number");
    if (!f.range.contains(x)) throw ConfigError(file_, k, out_of_range(f, x));
  }

  std::string file_;
  KeyPath path_;
};

// ---------------------------------------------------------------- emit (struct → YAML)

class Emitter {
 public:
  explicit Emitter(YAML::Emitter& e) : e_(e) {}

  template <class T>
  void field(const Field& f, T& x) {
    e_ << YAML::Key << f.key << YAML::Value;
    if constexpr (std::is_enum_v<T>) {
      e_ << enum_name(x);
    } else if constexpr (NumberList<T>::value) {
      e_ << YAML::Flow << YAML::BeginSeq;
      for (std::size_t i = 0; i < NumberList<T>::kSize; ++i) e_ << element(x, i);
      e_ << YAML::EndSeq;
    } else if constexpr (std::is_same_v<T, int>) {
      if (f.word && x == f.word_value) e_ << f.word;
      else e_ << x;
    } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
      e_ << calibration_text(x);
    } else {
      e_ << x;
    }
  }

  template <class Body>
  void section(const char* key, const char*, Body&& body) {
    e_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    e_ << YAML::EndMap;
  }

  void events(const Field& f, FaultSchedule& schedule) {
    e_ << YAML::Key << f.key << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < schedule.size(); ++i) {
      FaultEvent ev = schedule.event(i);
      e_ << YAML::Flow << YAML::BeginMap;
      visit_fields(*this, ev);
      e_ << YAML::EndMap;
    }
    e_ << YAML::EndSeq;
  }

 private:
  YAML::Emitter& e_;
};

// ---------------------------------------------------------------- equality: every value by key

using FieldValue = std::variant<double, long long, unsigned long long, bool, std::string>;

/// Every value of a configuration as (dotted key, value), list elements one by one.
class Collector {
 public:
  template <class T>
  void field(const Field& f, T& x) {
    const std::string k = path_.at(f.key);
    if constexpr (std::is_enum_v<T>) {
      out.emplace_back(k, static_cast<long long>(x));
    } else if constexpr (NumberList<T>::value) {
      for (std::size_t i = 0; i < NumberList<T>::kSize; ++i) out.emplace_back(index_key(k, i), element(x, i));
    } else if constexpr (std::is_same_v<T, int>) {
      out.emplace_back(k, static_cast<long long>(x));
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      out.emplace_back(k, static_cast<unsigned long long>(x));
    } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
      out.emplace_back(k, calibration_text(x));  // a table is known by its file
    } else {
      out.emplace_back(k, x);
    }
  }

  template <class Body>
  void section(const char* key, const char*, Body&& body) {
    path_.nest(path_.at(key), body);
  }

  void events(const Field& f, FaultSchedule& schedule) {
    const std::string k = path_.at(f.key);
    out.emplace_back(k + ".size", static_cast<long long>(schedule.size()));
    for (int i = 0; i < schedule.size(); ++i) {
      FaultEvent ev = schedule.event(i);
      path_.nest(index_key(k, static_cast<std::size_t>(i)), [&] { visit_fields(*this, ev); });
    }
  }

  std::vector<std::pair<std::string, FieldValue>> out;  ///< in list order

 private:
  KeyPath path_;
};

std::vector<std::pair<std::string, FieldValue>> collect(RunConfig rc) {
  Collector c;
  visit_fields(c, rc);
  return std::move(c.out);
}

// ---------------------------------------------------------------- the reference (docs/configuration.md)

/// A value as the reference shows it.
template <class T>
std::string value_text(const Field& f, const T& x) {
  if constexpr (std::is_enum_v<T>) {
    return enum_name(x);
  } else if constexpr (NumberList<T>::value) {
    std::string s = "[";
    for (std::size_t i = 0; i < NumberList<T>::kSize; ++i)
      s += (i ? ", " : "") + short_number(element(x, i));
    return s + "]";
  } else if constexpr (std::is_same_v<T, int>) {
    return f.word && x == f.word_value ? std::string(f.word) : std::to_string(x);
  } else if constexpr (std::is_same_v<T, bool>) {
    return x ? "true" : "false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return x;
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return std::to_string(x);
  } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
    return calibration_text(x);
  } else {
    return short_number(x);
  }
}

/// What a key accepts, as the reference shows it.
template <class T>
std::string allowed_text(const Field& f) {
  if constexpr (std::is_enum_v<T>) {
    return name_list<T>(" or ");
  } else if constexpr (NumberList<T>::value) {
    return std::to_string(NumberList<T>::kSize) + " numbers, each " + range_text(f.range);
  } else if constexpr (std::is_same_v<T, int>) {
    return "whole number " + range_text(f.range) + (f.word ? std::string(" or ") + f.word : std::string());
  } else if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "text, not empty, no control characters";
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return "whole number >= 0";
  } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
    return std::string("a calibration file or ") + kNoCalibration;
  } else {
    return range_text(f.range);
  }
}

/// Writes one Markdown table per top-level section (nested keys dotted), and the fault events'.
class ReferenceWriter {
 public:
  template <class T>
  void field(const Field& f, T& x) {
    row(path_.at(f.key), f.unit, f.required ? "required" : value_text(f, x), allowed_text<T>(f), f.doc);
  }

  template <class Body>
  void section(const char* key, const char* doc, Body&& body) {
    const std::string k = path_.at(key);
    if (depth_ == 0) {
      current_ = &sections_.emplace_back("## `" + k + "`: " + doc + "\n\n" + kHeader);
    } else {
      row(k, "", "", "mapping", doc);
    }
    ++depth_;
    path_.nest(k, body);
    --depth_;
    if (depth_ == 0) current_ = &top_;
  }

  void events(const Field& f, FaultSchedule&) {
    row(path_.at(f.key), "", "[]", "list of events (below)", f.doc);
    FaultEvent defaults;
    ReferenceWriter w;
    visit_fields(w, defaults);
    events_ = w.top_;
  }

  std::string markdown() const {
    std::string out = "## Top level\n\n" + std::string(kHeader) + top_;
    for (const std::string& s : sections_) out += "\n" + s;
    out += "\n## Fault events (`faults[i]`)\n\nEach element of `faults` is a mapping:\n\n" + std::string(kHeader) +
           events_;
    return out;
  }

 private:
  static constexpr const char* kHeader = "| key | unit | default | allowed | meaning |\n|---|---|---|---|---|\n";

  void row(const std::string& key, const std::string& unit, const std::string& def, const std::string& allowed,
           const std::string& doc) {
    *current_ += "| `" + key + "` | " + unit + " | " + def + " | " + allowed + " | " + doc + " |\n";
  }

  KeyPath path_;
  int depth_ = 0;
  std::string top_;
  std::vector<std::string> sections_;
  std::string* current_ = &top_;
  std::string events_;
};

void require(bool ok, const std::string& file, const std::string& key, const std::string& reason) {
  if (!ok) throw ConfigError(file, key, reason);
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key, std::string reason)
    : std::runtime_error(file + ": " + key + ": " + reason),
      file_(std::move(file)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

FaultKind parse_fault_kind(const std::string& s, const std::string& file, const std::string& key) {
  return parse_enum<FaultKind>(s, file, key, "fault kind");
}

FaultEvent parse_fault_event(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node || !node.IsMap()) throw ConfigError(file, key, "expected a mapping (thruster, kind, value, start_s, …)");
  FaultEvent e;
  Loader loader(file);
  const YAML::Node kind = node["kind"];
  const bool dead = kind && kind.IsScalar() && kind.Scalar() == enum_name(FaultKind::kDead);
  if (dead) loader.excuse("value");  // a dead thruster delivers nothing: its value is 0
  loader.map(node, key, [&] { visit_fields(loader, e); });
  if (dead && !node["value"]) e.value = 0.0;
  Checker::check_fault_event(e, file, key);
  return e;
}

std::string scenario_directory() {
  if (const char* env = std::getenv("AUV_SCENARIO_DIR"); env && *env) return env;
  return AUV_SCENARIO_DIR;
}

std::vector<std::string> scenario_names() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(scenario_directory(), ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".yaml") names.push_back(it->path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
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
  {
    RunConfig copy = rc;
    Checker checker(f);
    visit_fields(checker, copy);
  }
  // Rules joining several fields (each field's own range is in its list, config_fields.hpp).
  const ScenarioConfig& c = rc.scenario;
  const double ratio = c.plant_rate_hz / c.controller_rate_hz;
  require(ratio >= 1.0 && std::abs(ratio - std::round(ratio)) < 1e-9, f, "rates.plant_hz",
          "must be a whole multiple of rates.controller_hz");
  {
    const Mat6 m = mass_matrix(nominal_params(c.vehicle));
    const bool symmetric = (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * m.cwiseAbs().maxCoeff();
    const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff();
    require(symmetric && min_eig > 0.0, f, "vehicle",
            "the nominal mass matrix is not symmetric positive definite (smallest eigenvalue " + fmt_double(min_eig) +
                "): check mass_kg, radius_m and cg_below_centre_m");
  }
  {
    // The true plant integrates M⁻¹(…): its scaled M must be positive definite as well.
    const Mat6 m = mass_matrix(scaled_params(nominal_params(c.vehicle), c.plant.scaling));
    const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff();
    require(min_eig > 0.0, f, "plant",
            "the true plant's mass matrix is not positive definite (smallest eigenvalue " + fmt_double(min_eig) +
                "): check mass_scale and inertia_scale");
  }
  require(std::abs(std::cos(c.plant.initial.eta(4))) >= 1e-3, f, "plant.initial.eta[4]",
          "pitch at ±π/2 makes the kinematics singular");
  const ApismParams& p = c.controller;
  for (int i = 0; i < 6; ++i)
    require(p.k1(i) * p.k1(i) - 4.0 * p.k2(i) >= 0.0, f, "controller.k2[" + std::to_string(i) + "]",
            "k1² − 4·k2 must be >= 0 (got k1=" + fmt_double(p.k1(i)) + ", k2=" + fmt_double(p.k2(i)) + ")");
  require(!(p.active_allocation && p.mode == ControllerMode::kApismPaper), f, "controller.active_allocation",
          "the paper's law is passive FTC: use mode apism for the active allocation");
  require(!(p.lag_compensation.enabled && !(c.thrusters.lag_s > 0.0)), f, "controller.lag_compensation.enabled",
          "there is no lag to compensate: set thrusters.lag_s to the thrusters' calibrated lag (s)");
  require(!(c.fdi.estimator.common_rate > 0.0 && !(c.fdi.dither.felt_yaw_moment_nm > 0.0)), f,
          "fdi.estimator.common_rate",
          "needs a felt excitation (fdi.dither.felt_yaw_moment_nm > 0): without one the thrusters' common factor is "
          "unobservable and drifts with the model error (docs/fdi.md)");
  if (c.fdi.dither.felt_yaw_moment_nm > 0.0) {
    const double felt_n = felt_peak_n(thruster_matrix(c), c.fdi.dither.felt_yaw_moment_nm);
    require(felt_n < c.fdi.dither.amplitude_n, f, "fdi.dither.felt_yaw_moment_nm",
            "takes up to " + fmt_double(felt_n) + " N of a thruster, which leaves the null-space tones nothing "
            "within fdi.dither.amplitude_n = " + fmt_double(c.fdi.dither.amplitude_n) + " N");
  }
  require(std::abs(std::cos(c.reference.helix.pitch_rad)) >= 1e-3, f, "reference.helix.pitch_rad",
          "pitch at ±π/2 makes the kinematics singular");
  require(rc.stack.state_rate_hz <= c.plant_rate_hz, f, "stack.state_rate_hz", "must be <= rates.plant_hz");
  // The dead band the thrusters have and the one the controller is told of.
  for (const auto& [key, dead_band_n] : {std::pair{"plant.thruster_response.dead_band_n",
                                                   c.plant.thruster_response.dead_band_n},
                                         std::pair{"thrusters.dead_band_n", c.thrusters.dead_band_n}})
    require(dead_band_n < c.thrusters.umax_n, f, key,
            "must be below thrusters.umax_n = " + fmt_double(c.thrusters.umax_n) + " N (got " +
                fmt_double(dead_band_n) + "): no command would deliver thrust");
}

std::vector<std::string> thruster_knowledge_notes(const ScenarioConfig& c) {
  std::vector<std::string> notes;
  const ThrusterResponseParams& emulated = c.plant.thruster_response;
  if (!emulated.enabled) return notes;
  const auto note = [&](const char* what, const char* unit, double truth, double told, const std::string& users) {
    if (told == truth || users.empty()) return;
    notes.push_back(fmt::format("plant.thruster_response.{0} is {1} {3} but thrusters.{0}, what the controller is "
                                "told, is {2} {3}: the wrong value reaches {4} (set thrusters.{0} to the "
                                "thrusters' calibrated one)",
                                what, truth, told, unit, users));
  };
  const std::string fdi = c.fdi.enabled ? "the motion estimator (fdi.enabled)" : "";
  const std::string lag_users =
      c.controller.lag_compensation.enabled
          ? (fdi.empty() ? std::string() : fdi + " and ") + "the lag compensation (controller.lag_compensation)"
          : fdi;
  note("lag_s", "s", emulated.lag_s, c.thrusters.lag_s, lag_users);
  note("dead_band_n", "N", emulated.dead_band_n, c.thrusters.dead_band_n, fdi);
  return notes;
}

void warn_thruster_knowledge(const ScenarioConfig& c) {
  for (const std::string& n : thruster_knowledge_notes(c)) spdlog::warn("{}", n);
}

namespace {

/// Counts a stream's documents and keeps the mark of the second one's root, building no nodes.
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override { root_ = true; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { on_node(m, true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { on_node(m, false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override {
    on_node(m, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    on_node(m, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    on_node(m, false);
  }
  void OnMapEnd() override {}

  /// Parses every document of `text` (throws YAML::ParserException as YAML::LoadAll does).
  void count(const std::string& text) {
    std::istringstream in(text);
    YAML::Parser parser(in);
    // yaml-cpp 0.7 (Debian 12) reports an endless run of null documents, each at the same place,
    // for some text (a stray leading ','): YAML::LoadAll then never returns and fills memory
    // (yaml-cpp issue 1040, fixed upstream by PR 1319). A document that did not move is not a document.
    while (parser.HandleNextDocument(*this) && !stuck_) ++documents_;
  }
  int documents() const { return documents_; }
  /// Where the second document's root is (line -1 when unknown).
  const YAML::Mark& second() const { return second_; }

 private:
  void on_node(const YAML::Mark& m, bool null) {
    if (!root_) return;
    root_ = false;
    stuck_ = null && last_null_pos_ == m.pos;
    last_null_pos_ = null ? m.pos : -1;
    if (documents_ == 1) second_ = m;
  }
  bool root_ = false, stuck_ = false;
  int last_null_pos_ = -1;
  int documents_ = 0;
  YAML::Mark second_ = YAML::Mark::null_mark();
};

}  // namespace

YAML::Node load_yaml_string(const std::string& yaml, const std::string& file) {
  DocumentCounter counter;
  YAML::Node first;
  try {
    counter.count(yaml);
    if (counter.documents() > 0) first = YAML::Load(yaml);  // the first document only
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (counter.documents() == 0 || first.IsNull())
    throw ConfigError(file, "(file)", "no keys: a scenario is a YAML mapping (e.g. 'scenario: name'), this file is empty");
  if (counter.documents() > 1) {
    const int line = counter.second().line;
    throw ConfigError(file, "(document 2)",
                      "a second YAML document" + (line >= 0 ? " at line " + std::to_string(line + 1) : std::string()) +
                          ": a file holds one scenario");
  }
  check_duplicate_keys_everywhere(first, file);
  return first;
}

YAML::Node load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path, "(file)", "is a directory, not a scenario file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "(file)", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(path, "(file)", "cannot read file");
  return load_yaml_string(ss.str(), path);
}

namespace {
RunConfig load_document(const YAML::Node& root, const std::string& file) {
  RunConfig rc;
  Loader loader(file);
  loader.map(root, "", [&] { visit_fields(loader, rc); });
  validate(rc, file);
  rc.source = file;
  return rc;
}
}  // namespace

RunConfig load_run_config_from_string(const std::string& yaml, const std::string& file) {
  return load_document(load_yaml_string(yaml, file), file);
}

RunConfig load_run_config(const std::string& name_or_path) {
  const std::string path = resolve_scenario_path(name_or_path);
  std::error_code ec;
  if (path != name_or_path && !std::filesystem::exists(path, ec))
    throw ConfigError(path, "(file)", "no such scenario '" + name_or_path + "' (looked for " + path + ")");
  return load_document(load_yaml_file(path), path);
}

std::string to_yaml(const RunConfig& rc) {
  RunConfig copy = rc;
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Comment("Resolved configuration (every value); loadable with --scenario this-file.yaml");
  e << YAML::BeginMap;
  Emitter emitter(e);
  visit_fields(emitter, copy);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string first_difference(const RunConfig& a, const RunConfig& b) {
  const auto x = collect(a);
  const auto y = collect(b);
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (x[i] != y[i]) return x[i].first;
  if (x.size() != y.size()) return x.size() < y.size() ? y[x.size()].first : x[y.size()].first;
  return "";
}

bool equal(const RunConfig& a, const RunConfig& b) { return first_difference(a, b).empty(); }

std::vector<RunConfigFile> run_config_files(const RunConfig& rc) {
  std::vector<RunConfigFile> files;
  RunConfig written = rc;
  if (std::optional<Calibration>& cal = written.scenario.plant.thruster_response.calibration) {
    std::ifstream in(cal->source, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in) throw std::runtime_error(cal->source + ": cannot read the calibration");
    files.push_back({kRunCalibrationFile, text.str()});
    cal->source = kRunCalibrationFile;  // relative to config.yaml: the folder stays whole when moved
  }
  files.insert(files.begin(), {"config.yaml", to_yaml(written)});
  return files;
}

void write_run_config(const std::string& dir, const RunConfig& rc) {
  namespace fs = std::filesystem;
  for (const RunConfigFile& f : run_config_files(rc)) {
    const fs::path path = fs::path(dir) / f.name;
    // The calibration re-written in place (a run folder re-run) is its own source: leave it.
    if (f.name != "config.yaml" && rc.scenario.plant.thruster_response.calibration) {
      std::error_code ec;
      if (fs::equivalent(rc.scenario.plant.thruster_response.calibration->source, path, ec)) continue;
    }
    write_text_file(path.string(), f.text);
  }
}

std::string configuration_reference_markdown() {
  RunConfig defaults;
  ReferenceWriter writer;
  visit_fields(writer, defaults);
  return "# Configuration reference\n\n"
         "<!-- Generated from the field lists in io/include/auv/io/config_fields.hpp: do not edit. Regenerate with\n"
         "     cmake --build build --target config_reference && build/tests/io/config_reference > "
         "docs/configuration.md\n"
         "     (the io test \"docs/configuration.md is generated from the field lists\" fails when it is stale). -->\n\n"
         "A scenario file (`deploy/scenarios/*.yaml`, or any path given to `--scenario`) is one YAML mapping.\n"
         "Every key is optional: a key not given keeps the default below (the paper's setup), except the\n"
         "fault-event keys marked required. `auv-sim check --scenario F --write out.yaml` writes every key.\n\n"
         "Refused, with the file, the key and the reason (exit status 2): an empty file, a directory, a\n"
         "second YAML document, a YAML syntax error, an unknown key, a key with no value, a key given twice,\n"
         "a value of the wrong type, a number that is not finite, text that is not UTF-8, and a value\n"
         "outside `allowed`. Rules that\n"
         "join several keys are checked as well: `rates.plant_hz` is a whole multiple of\n"
         "`rates.controller_hz`; `stack.state_rate_hz` <= `rates.plant_hz`; k1² − 4·k2 >= 0 for each axis;\n"
         "the nominal and the true plant's mass matrices are positive definite; pitch (initial and\n"
         "reference) is not ±π/2; `controller.active_allocation` needs mode `apism`; an event's value\n"
         "suits its kind (effectiveness in [0, 1], |thrust| <= 1e4 N).\n\n" +
         writer.markdown();
}

}  // namespace auv::io
