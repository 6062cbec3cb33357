#pragma once
/// What every fuzz target shares: how a broken property is reported (a crash libFuzzer records).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

namespace auv::fuzz {

/// Prints why the input broke a property and aborts, so libFuzzer saves it as a crash.
[[noreturn]] inline void fail(const std::string& why) {
  std::fprintf(stderr, "fuzz property broken: %s\n", why.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs body; an exception other than Allowed is a bug (its type and message are reported).
template <class Allowed, class Body>
void only_throws(Body&& body) {
  try {
    body();
  } catch (const Allowed&) {
  } catch (const std::exception& e) {
    fail(std::string("unexpected exception ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    fail("unexpected exception of a type not derived from std::exception");
  }
}

}  // namespace auv::fuzz
