#pragma once
/// The command-line policy every executable shares: numbers must be finite and within their
/// range (CLI11's own checks let "nan" through), and a usage error is one line on stderr with
/// exit status 2 (kExitUsage), never CLI11's own codes. Header-only: CLI11 is header-only too.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace auv::io::cli {

/// Exit status of a usage error (the same as an invalid configuration: bad input).
inline constexpr int kExitUsage = 2;

/// A number within [lo, hi] (either bound may be infinite); NaN and ±Inf are refused.
inline CLI::Validator range(double lo, double hi) {
  const std::string desc = "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "expected a number, got '" + text + "'";
        if (!std::isfinite(v)) return "must be a finite number, got '" + text + "'";
        if (v < lo || v > hi)
          return "must be within [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "], got " + text;
        return {};
      },
      desc);
}

/// A finite number > 0.
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "expected a number, got '" + text + "'";
        if (!std::isfinite(v) || v <= 0.0) return "must be a finite number > 0, got '" + text + "'";
        return {};
      },
      "FINITE > 0");
}

/// A finite number >= 0.
inline CLI::Validator non_negative() { return range(0.0, HUGE_VAL); }

/// A finite number (any sign).
inline CLI::Validator finite() { return range(-HUGE_VAL, HUGE_VAL); }

/// Parses argv into app. Returns nullopt to go on, or the status to exit with: 0 after --help
/// (printed to stdout), kExitUsage after a usage error (one line on stderr naming the program).
inline std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::CallForVersion& e) {
    std::fprintf(stdout, "%s\n", e.what());
    return 0;
  } catch (const CLI::ParseError& e) {
    const std::string name = argc > 0 ? std::string(argv[0]).substr(std::string(argv[0]).find_last_of('/') + 1) : "";
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: usage error: %s (see --help)\n", name.c_str(), what.c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

}  // namespace auv::io::cli
