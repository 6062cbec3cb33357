#include "auv/io/run_folder.hpp"

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "auv/core/limits.hpp"

namespace auv::io {
namespace {

const char* const kEtaNames[6] = {"x", "y", "z", "phi", "theta", "psi"};
const char* const kNuNames[6] = {"u", "v", "w", "p", "q", "r"};

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

std::string json_opt(const std::optional<double>& v) { return v ? json_number(*v) : "null"; }

std::string json_array(const std::optional<std::array<double, 6>>& a) {
  if (!a) return "null";
  std::string s = "[";
  for (std::size_t i = 0; i < 6; ++i) s += (i ? ", " : "") + json_number((*a)[i]);
  return s + "]";
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

void append_csv_number(std::string& b, double x, bool comma) {
  char tmp[32];
  char* p = tmp;
  if (comma) *p++ = ',';
  p = std::to_chars(p, tmp + sizeof tmp, x).ptr;  // shortest round-trip form
  b.append(tmp, static_cast<std::size_t>(p - tmp));
}

void judge_true_state(TimeseriesRow& row, const Vec6& true_eta, const Vec6& true_nu, const Vec6& measured_nu,
                      const Vec6& nu_err) {
  row.eta = true_eta;
  row.eta_err = pose_error(true_eta, row.eta_d);
  row.nu = true_nu;
  row.nu_err = nu_err + (true_nu - measured_nu);
}

TimeseriesRow to_row(const StepRecord& r) {
  TimeseriesRow row;
  // The vehicle as it really moved: with sensor noise the controller's own η̃ and ν̃ hold the noise, and the
  // bands of spec §5 judge the vehicle. Without noise the row holds the controller's own errors, as a stack's
  // monitor records them (a baseline without ν_c reports ν̃ = 0, a zero-thrust step zero errors).
  const bool measured_exactly = r.truth.eta == r.state.eta && r.truth.nu == r.state.nu;
  row.t = r.truth.t;
  row.eta = r.truth.eta;
  row.eta_d = r.reference.eta;
  row.eta_err = r.control.eta_err;
  row.nu = r.truth.nu;
  row.nu_err = r.control.nu_err;
  if (!measured_exactly) judge_true_state(row, r.truth.eta, r.truth.nu, r.state.nu, r.control.nu_err);
  row.cmd = r.control.u;
  row.applied = r.applied;
  row.effectiveness = r.effectiveness;
  row.beta_hat = r.control.beta_hat;
  return row;
}

std::string timeseries_header() {
  std::string h = "t";
  for (auto n : kEtaNames) h += std::string(",") + n;
  for (auto n : kEtaNames) h += std::string(",") + n + "d";
  for (auto n : kEtaNames) h += std::string(",err_") + n;
  for (auto n : kNuNames) h += std::string(",") + n;
  for (auto n : kNuNames) h += std::string(",err_") + n;
  for (int i = 1; i <= 8; ++i) h += ",cmd" + std::to_string(i);
  for (int i = 1; i <= 8; ++i) h += ",app" + std::to_string(i);
  for (int i = 1; i <= 8; ++i) h += ",e" + std::to_string(i);
  return h + ",beta_hat";
}

TimeseriesWriter::TimeseriesWriter(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  buf_.reserve(1 << 16);
  buf_ = timeseries_header() + "\n";
}

TimeseriesWriter::~TimeseriesWriter() {
  if (f_) {
    std::fwrite(buf_.data(), 1, buf_.size(), f_);
    std::fclose(f_);
  }
}

void TimeseriesWriter::write(const TimeseriesRow& r) {
  // One row into a stack buffer, then one append: 56 numbers of at most 24 characters each.
  char line[56 * 25 + 2];
  char* p = line;
  char* const end = line + sizeof line;
  auto put = [&](double x) {
    p = std::to_chars(p, end, x).ptr;
    *p++ = ',';
  };
  put(r.t);
  for (const Vec6* v : {&r.eta, &r.eta_d, &r.eta_err, &r.nu, &r.nu_err})
    for (int i = 0; i < 6; ++i) put((*v)(i));
  for (const Vec8* v : {&r.cmd, &r.applied, &r.effectiveness})
    for (int i = 0; i < 8; ++i) put((*v)(i));
  put(r.beta_hat);
  p[-1] = '\n';  // the last comma becomes the end of the line
  buf_.append(line, static_cast<std::size_t>(p - line));
  if (buf_.size() > (1u << 16)) {
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
    buf_.clear();
  }
}

void TimeseriesWriter::close() {
  if (!f_) return;
  const bool ok = std::fwrite(buf_.data(), 1, buf_.size(), f_) == buf_.size();
  buf_.clear();
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
}

std::vector<TimeseriesRow> read_timeseries(const std::string& path) {
  std::vector<TimeseriesRow> rows;
  for_each_timeseries_row(path, [&](const TimeseriesRow& r) { rows.push_back(r); });
  return rows;
}

void for_each_timeseries_row(const std::string& path, const std::function<void(const TimeseriesRow&)>& on_row) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != timeseries_header())
    throw std::runtime_error(path + ":1: not a timeseries.csv header");
  std::vector<double> v;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    v.clear();
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      v.push_back(std::strtod(p, &end));
      if (end == p) throw std::runtime_error(path + ":" + std::to_string(lineno) + ": not a number");
      p = end;
      if (*p == ',') ++p;
    }
    if (v.size() != 1 + 5 * 6 + 3 * 8 + 1)
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected 56 columns, got " +
                               std::to_string(v.size()));
    TimeseriesRow r;
    std::size_t k = 0;
    r.t = v[k++];
    for (Vec6* x : {&r.eta, &r.eta_d, &r.eta_err, &r.nu, &r.nu_err})
      for (int i = 0; i < 6; ++i) (*x)(i) = v[k++];
    for (Vec8* x : {&r.cmd, &r.applied, &r.effectiveness})
      for (int i = 0; i < 8; ++i) (*x)(i) = v[k++];
    r.beta_hat = v[k++];
    on_row(r);
  }
}

namespace {

MetricsParams metrics_params(const ScenarioConfig& c) {
  MetricsParams mp = c.metrics;
  mp.umax_n = c.thrusters.umax_n;
  return mp;
}

}  // namespace

std::optional<double> fault_onset(const ScenarioConfig& c) {
  return c.faults.size() > 0 ? std::optional<double>(c.faults.first_onset_s()) : std::nullopt;
}

RunSummaryBuilder::RunSummaryBuilder(const ScenarioConfig& c)
    : config_(c), metrics_(fault_onset(c), metrics_params(c)) {}

bool RunSummaryBuilder::add(const TimeseriesRow& r) {
  if (failure_) return false;
  last_t_ = r.t;
  failure_ = check_divergence(r.t, r.eta, r.nu);
  if (failure_) return false;
  metrics_.add(MetricsSample{r.t, r.eta_err, r.nu_err, r.cmd, r.beta_hat});
  return true;
}

RunSummary RunSummaryBuilder::finish() const {
  const ScenarioConfig& c = config_;
  RunSummary s;
  s.scenario = c.name;
  s.controller = to_string(c.controller.mode);
  s.allocation = to_string(c.allocation);
  s.epsilon = c.metrics.epsilon;
  s.duration_s = last_t_.value_or(0.0);
  s.fault_onset_s = fault_onset(c);
  s.failure = failure_;
  if (!failure_) s.metrics = metrics_.result();
  if (c.faults.size() > 0) {
    const PlantModel plant = true_plant_model(c);
    s.limit_pseudo_inverse_s =
        physical_limit_time(plant, c.reference, c.faults, AllocationStrategy::kPseudoInverse, s.duration_s);
    s.limit_minmax_s = physical_limit_time(plant, c.reference, c.faults, AllocationStrategy::kMinMax, s.duration_s);
  }
  return s;
}

StepSummaryBuilder::StepSummaryBuilder(const ScenarioConfig& c)
    : rows_(c), fdi_(fault_onset(c)), fdi_enabled_(c.fdi.enabled) {}

void StepSummaryBuilder::add(const StepRecord& rec) {
  rows_.add(to_row(rec));
  if (rec.fdi) fdi_.add(rec.truth.t, *rec.fdi, rec.effectiveness);
}

RunSummary StepSummaryBuilder::finish() const {
  RunSummary s = rows_.finish();
  if (fdi_enabled_) s.fdi = fdi_.finish();
  return s;
}

RunSummary summarize_run(const std::vector<TimeseriesRow>& rows, const ScenarioConfig& c) {
  RunSummaryBuilder b(c);
  for (const auto& r : rows)
    if (!b.add(r)) break;
  return b.finish();
}

std::string describe(const Divergence& d) {
  const char* const name = d.in_nu ? kNuNames[d.index] : kEtaNames[d.index];
  return fmt::format("{} at t = {} s: {}[{}] ({}) = {}{}", d.non_finite ? "state not finite" : "state diverged",
                     d.time_s, d.in_nu ? "nu" : "eta", d.index, name, d.value,
                     d.non_finite ? "" : fmt::format(", beyond the bound |nu| <= {}", d.bound));
}

std::string to_json(const RunSummary& s) {
  // A failed run reports no figure as if it were valid: every metric is null. Healthy files keep
  // their keys; "valid", "failure" and "recovery_note" appear only when they have something to say.
  const bool ok = !s.failure;
  const RunMetrics& m = s.metrics;
  auto num = [ok](double v) { return ok ? json_number(v) : std::string("null"); };
  std::string o = "{\n";
  o += "  \"scenario\": " + json_string(s.scenario) + ",\n";
  o += "  \"controller\": " + json_string(s.controller) + ",\n";
  o += "  \"allocation\": " + json_string(s.allocation) + ",\n";
  if (!ok) {
    o += "  \"valid\": false,\n";
    o += "  \"failure\": {\"time_s\": " + json_number(s.failure->time_s) + ", \"reason\": " +
         json_string(describe(*s.failure)) + "},\n";
  }
  o += "  \"duration_s\": " + json_number(s.duration_s) + ",\n";
  o += "  \"fault_onset_s\": " + json_opt(s.fault_onset_s) + ",\n";
  o += "  \"epsilon\": " + json_number(s.epsilon) + ",\n";
  o += "  \"settle_time_s\": " + json_opt(m.settle_time_s) + ",\n";
  o += "  \"hold_until_s\": " + json_opt(m.hold_until_s) + ",\n";
  o += "  \"recovery_time_s\": " + json_opt(m.recovery_time_s) + ",\n";
  if (m.recovery_note == RecoveryNote::kFaultAfterEnd)
    o += "  \"recovery_note\": " +
         json_string(fmt::format("fault at {} s is after the end of the run ({} s)", s.fault_onset_s.value_or(0.0),
                                 s.duration_s)) +
         ",\n";
  o += "  \"pose_recovery_time_s\": " + json_opt(m.pose_recovery_time_s) + ",\n";
  o += "  \"max_abs_eta_error_after_recovery\": " + json_array(m.max_abs_eta_error_after_recovery) + ",\n";
  o += "  \"max_abs_nu_error_after_recovery\": " + json_array(m.max_abs_nu_error_after_recovery) + ",\n";
  o += "  \"rms_position_error_m\": " + json_opt(m.rms_position_error_m) + ",\n";
  o += "  \"rms_attitude_error_rad\": " + json_opt(m.rms_attitude_error_rad) + ",\n";
  o += "  \"saturation_fraction\": " + num(m.saturation_fraction) + ",\n";
  o += "  \"chatter_sign_changes_per_s\": " + num(m.chatter_sign_changes_per_s) + ",\n";
  o += "  \"beta_hat_end\": " + num(m.beta_hat_end) + ",\n";
  o += "  \"physical_limit_s\": {\"pseudo_inverse\": " + json_opt(s.limit_pseudo_inverse_s) +
       ", \"minmax\": " + json_opt(s.limit_minmax_s) + "}";
  if (s.fdi) {
    const FdiMetrics& f = *s.fdi;
    std::string est = "[";
    for (int i = 0; i < kThrusters; ++i) est += (i ? ", " : "") + json_number(f.final_estimate(i));
    o += ",\n  \"fdi\": {\"effectiveness_estimate\": " + est + "], \"detection_time_s\": " +
         json_opt(f.detection_time_s) + ", \"isolation_time_s\": " + json_opt(f.isolation_time_s) +
         ", \"isolation_tight_time_s\": " + json_opt(f.isolation_tight_time_s) +
         ", \"max_error_after_onset\": " + json_opt(f.max_error_after_onset) +
         ", \"false_alarm_s\": " + json_opt(f.false_alarm_s) +
         ", \"inconsistent_s\": " + json_opt(f.inconsistent_s) +
         ", \"settle_fire_share\": " + json_number(f.settle_fire_share) +
         ", \"isolation_tolerance\": " + json_number(kIsolationTolerance) +
         ", \"isolation_tight_tolerance\": " + json_number(kIsolationTightTolerance) + "}";
  }
  return o + "\n}\n";
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot rename: " + ec.message());
}

}  // namespace auv::io
