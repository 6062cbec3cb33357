// stack.realtime (config, validation, the fallback, DDS's receive thread) and the --timing-out figures.
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "auv/dds/participant.hpp"
#include "auv/io/config.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"
#include "timing_figures.hpp"

namespace auv {
namespace {

constexpr std::int64_t kMs = 1'000'000;

/// Loads yaml and validates stack.realtime as auv-controller does; returns the error (or fails).
io::ConfigError realtime_error(const std::string& yaml, const std::string& key) {
  try {
    const io::RunConfig rc = io::load_run_config_from_string(yaml, "rt.yaml");
    io::validate(rc.stack.realtime, "rt.yaml");
  } catch (const io::ConfigError& e) {
    CHECK(e.file() == "rt.yaml");
    CHECK(e.key() == key);
    return e;
  }
  FAIL("no error for:\n" << yaml);
  return io::ConfigError("", "", "");
}

/// Runs body in a child process (its environment and DDS domain its own); returns what it wrote, or "exit N".
std::string in_child(const std::function<std::string()>& body) {
  int fds[2];
  REQUIRE(pipe(fds) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    const std::string line = body();
    if (write(fds[1], line.data(), line.size()) != static_cast<ssize_t>(line.size())) _exit(4);
    _exit(0);
  }
  close(fds[1]);
  std::string got;
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "exit " + std::to_string(WEXITSTATUS(status));
  return got;
}

/// In a child: without privileges (nobody, RLIMIT_RTPRIO and RLIMIT_MEMLOCK 0), so the kernel refuses.
void drop_privileges() {
  const rlimit zero{0, 0};
  setrlimit(RLIMIT_RTPRIO, &zero);
  setrlimit(RLIMIT_MEMLOCK, &zero);
  if (getuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
}

/// The scheduling of this process's threads named `name`: "FIFO 80", "OTHER", one per line.
std::string thread_policies(const std::string& name) {
  std::string out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string n;
    std::getline(comm, n);
    if (n != name) continue;
    const pid_t tid = std::atoi(task.path().filename().c_str());
    sched_param sp{};
    const int policy = sched_getscheduler(tid);
    (void)sched_getparam(tid, &sp);
    out += policy == SCHED_FIFO ? "FIFO " + std::to_string(sp.sched_priority) + "\n" : std::string("OTHER\n");
  }
  return out;
}

/// thread_policies(name) once a thread of that name shows (a new thread names itself: poll up to 1 s); "" if none does.
std::string named_thread_policies(const std::string& name) {
  std::string out;
  for (int i = 0; i < 100 && (out = thread_policies(name)).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return out;
}

/// How many of this process's threads run SCHED_FIFO.
int fifo_threads() {
  int n = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task"))
    n += sched_getscheduler(std::atoi(task.path().filename().c_str())) == SCHED_FIFO ? 1 : 0;
  return n;
}

/// The CPUs thread `tid` (0: the caller) may run on, as "0,1"; "?" when unreadable.
std::string cpus_of(pid_t tid) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(tid, sizeof set, &set) != 0) return "?";
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) out += (out.empty() ? "" : ",") + std::to_string(c);
  return out;
}

/// cpus_of() of every thread of this process but the caller, the distinct answers (compared whole) joined by " | ".
std::string other_threads_cpus() {
  std::set<std::string> distinct;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    const pid_t tid = std::atoi(task.path().filename().c_str());
    if (tid != gettid()) distinct.insert(cpus_of(tid));
  }
  std::string out;
  for (const std::string& c : distinct) out += (out.empty() ? "" : " | ") + c;
  return out;
}

/// A participant on a domain no test uses at the same time (218: controller_plant_restart, RUN_SERIAL).
constexpr int kQuietDomain = 218;

io::RealtimeParams fifo80() {
  io::RealtimeParams r;
  r.policy = io::RealtimePolicy::kFifo;
  r.priority = 80;
  return r;
}

}  // namespace

TEST_CASE("stack.realtime: defaults other, 0, false, -1, fifo with priority, memory and CPU on request",
          "[realtime][config]") {
  const io::RealtimeParams d = io::load_run_config("fault1").stack.realtime;
  CHECK(d.policy == io::RealtimePolicy::kOther);
  CHECK(d.priority == 0);
  CHECK_FALSE(d.lock_memory);
  CHECK(d.cpu == -1);
  CHECK(d.dds_receive);  // with fifo only
  const io::RunConfig rc = io::load_run_config_from_string(
      "stack:\n  realtime:\n    policy: fifo\n    priority: 80\n    lock_memory: true\n    cpu: 1\n", "rt.yaml");
  CHECK(rc.stack.realtime.policy == io::RealtimePolicy::kFifo);
  CHECK(rc.stack.realtime.priority == 80);
  CHECK(rc.stack.realtime.lock_memory);
  CHECK(rc.stack.realtime.cpu == 1);
  CHECK_NOTHROW(io::validate(rc.stack.realtime, "rt.yaml"));
  // Written back and read again: the same.
  const io::RunConfig back = io::load_run_config_from_string(io::to_yaml(rc), "back.yaml");
  CHECK(io::equal(rc, back));
  CHECK(io::to_yaml(rc).find("\n  realtime:\n    policy: fifo\n") != std::string::npos);
}

TEST_CASE("stack.realtime: bad values name the file, the key and the reason", "[realtime][config]") {
  CHECK_THAT(realtime_error("stack:\n  realtime:\n    policy: rr\n", "stack.realtime.policy").reason(),
             Catch::Contains("fifo"));
  realtime_error("stack:\n  realtime:\n    policy: fifo\n    priority: 100\n", "stack.realtime.priority");
  realtime_error("stack:\n  realtime:\n    priority: -1\n", "stack.realtime.priority");
  realtime_error("stack:\n  realtime:\n    cpu: -2\n", "stack.realtime.cpu");
  realtime_error("stack:\n  realtime:\n    lock_memory: 3\n", "stack.realtime.lock_memory");
  realtime_error("stack:\n  realtime:\n    colour: red\n", "stack.realtime.colour");
  realtime_error("stack:\n  realtime:\n    dds_receive: 2\n", "stack.realtime.dds_receive");
  // The rule joining two fields.
  CHECK_THAT(realtime_error("stack:\n  realtime:\n    policy: fifo\n", "stack.realtime.priority").reason(),
             Catch::Contains("1..99 with policy fifo"));
  CHECK_THAT(realtime_error("stack:\n  realtime:\n    priority: 10\n", "stack.realtime.priority").reason(),
             Catch::Contains("0 with policy other"));
}

TEST_CASE("apply_realtime: nothing asked, nothing done, no warning", "[realtime]") {
  const node::RealtimeOutcome o = node::apply_realtime(io::RealtimeParams{});
  CHECK(o.asked.empty());
  CHECK(o.warning().empty());
  CHECK(o.running == "SCHED_OTHER, memory not locked, on any CPU");
}

TEST_CASE("apply_realtime without the permission: one warning with what was asked, the errno and what runs",
          "[realtime]") {
  const std::string got = in_child([] {
    drop_privileges();
    io::RealtimeParams r;
    r.policy = io::RealtimePolicy::kFifo;
    r.priority = 80;
    r.lock_memory = true;
    r.cpu = 0;  // allowed: pinning needs no privilege
    const node::RealtimeOutcome o = node::apply_realtime(r);
    return std::to_string(o.fifo) + std::to_string(o.memory_locked) + std::to_string(o.pinned) + "\n" +
           o.warning();
  });
  INFO(got);
  CHECK(got.rfind("001\n", 0) == 0);  // neither SCHED_FIFO nor mlockall, but the CPU
  CHECK_THAT(got, Catch::Contains("asked SCHED_FIFO 80, mlockall, CPU 0"));
  CHECK_THAT(got, Catch::Contains("SCHED_FIFO refused: Operation not permitted (EPERM)"));
  CHECK_THAT(got, Catch::Contains("mlockall refused:"));
  CHECK_THAT(got, Catch::Contains("runs SCHED_OTHER, memory not locked, on CPU 0 instead"));
  CHECK_THAT(got, Catch::Contains("CAP_SYS_NICE"));  // how to grant it
  CHECK(got.find('\n', 4) == std::string::npos);  // one line
}

TEST_CASE("apply_realtime: a CPU the machine lacks is refused with its errno", "[realtime]") {
  io::RealtimeParams r;
  r.cpu = io::kMaxCpuIndex;
  // Run in a thread of its own so the test runner's affinity stays as it is, were it granted.
  node::RealtimeOutcome o;
  std::thread([&] { o = node::apply_realtime(r); }).join();
  CHECK_FALSE(o.pinned);
  CHECK_THAT(o.warning(), Catch::Contains("CPU 1023 refused: Invalid argument (EINVAL)"));
  CHECK_THAT(o.warning(), !Catch::Contains("permissions"));  // not a permission: no such hint
}

TEST_CASE("duration histogram: exact small values, quantiles within 1.6 %, exact max", "[timing]") {
  controller::DurationHistogram h;
  CHECK(h.quantile_ns(0.5) == 0.0);
  for (int v = 1; v <= 20; ++v) h.add(v);
  CHECK(h.quantile_ns(0.5) == 10.0);
  CHECK(h.quantile_ns(1.0) == 20.0);
  controller::DurationHistogram big;
  for (int i = 1; i <= 1000; ++i) big.add(static_cast<std::int64_t>(i) * 1000);  // 1..1000 µs
  CHECK(big.count() == 1000);
  CHECK(big.max_ns() == 1'000'000);
  CHECK(big.quantile_ns(0.5) == Approx(500'000).epsilon(0.016));
  CHECK(big.quantile_ns(0.99) == Approx(990'000).epsilon(0.016));
  CHECK(big.quantile_ns(1.0) <= 1'000'000);
  big.add(-5);  // a negative duration counts as 0
  CHECK(big.quantile_ns(0.0001) == 0.0);
  big.add(std::int64_t{1} << 50);  // beyond the last octave: the last bin, max exact
  CHECK(big.max_ns() == std::int64_t{1} << 50);
}

TEST_CASE("timing figures: period error and misses, states seen by seq span, answered within a period",
          "[timing]") {
  controller::TimingFigures f(10 * kMs);
  for (const std::int64_t p : {10 * kMs, 12 * kMs, 8 * kMs, 21 * kMs, 20 * kMs}) f.add_period(p);
  CHECK(f.periods() == 5);
  CHECK(f.misses() == 1);  // 21 ms: error 11 ms > one period; 20 ms: exactly one, not a miss
  CHECK(f.period_error().max_ns() == 11 * kMs);
  // Writer 7 seqs 5..14 with 3 lost (10 seen), then a restarted writer 9 seqs 1..5 (5 seen).
  for (const std::uint64_t seq : {5, 6, 7, 9, 10, 13, 14}) f.add_state_used(7, seq);
  for (const std::uint64_t seq : {1, 2, 3, 4, 5}) f.add_state_used(9, seq);
  CHECK(f.states_seen() == 15);
  for (int i = 0; i < 11; ++i) f.add_answer(2 * kMs);
  f.add_answer(10 * kMs);      // exactly one period: answered
  f.add_answer(10 * kMs + 1);  // later: not
  CHECK(f.states_answered() == 12);
  CHECK(f.states_answered_fraction() == Approx(12.0 / 15.0));
  f.add_compute(3'000);
  const std::string j = f.to_json();
  for (const char* key : {"\"periods\": 5", "\"period_error_us\": {\"p50\": ", "\"p99\": ", "\"max\": 11000.000",
                          "\"compute_us\": {\"p50\": 2.976", "\"max\": 3.000}", "\"misses\": 1", "\"states_seen\": 15",
                          "\"states_answered\": 12", "\"states_answered_fraction\": 0.800000"})
    CHECK_THAT(j, Catch::Contains(key));
  CHECK(j.front() == '{');
  CHECK(j.substr(j.size() - 2) == "}\n");
}

TEST_CASE("dds_receive: Cyclone's one receive thread at the control thread's SCHED_FIFO priority and only with fifo",
          "[realtime]") {
  io::RealtimeParams r = fifo80();
  const std::string config = node::dds_receive_config(r);
  CHECK_THAT(config, Catch::Contains("<MultipleReceiveThreads>false</MultipleReceiveThreads>"));
  CHECK_THAT(config, Catch::Contains("<Thread name=\"recv\"><Scheduling><Class>realtime</Class>"
                                     "<Priority>80</Priority>"));
  r.dds_receive = false;
  CHECK(node::dds_receive_config(r).empty());
  CHECK(node::dds_receive_config(io::RealtimeParams{}).empty());  // other: nothing
}

TEST_CASE("dds_receive: a participant made after use_dds_receive_realtime receives on one SCHED_FIFO thread and "
          "when refused it is made as before",
          "[realtime]") {
  // Granted (root here, and in CI): Cyclone's "recv" thread runs SCHED_FIFO 80 and no "recvUC" is started.
  const std::string granted = in_child([] {
    node::use_default_dds_config();
    if (!node::use_dds_receive_realtime(fifo80())) return std::string("refused");
    dds::DomainParticipant p(kQuietDomain);
    const std::string recv = named_thread_policies("recv");
    return "recv: " + recv + "recvUC: " + thread_policies("recvUC");
  });
  INFO(granted);
  if (granted == "refused") {
    WARN("SCHED_FIFO is not permitted here: the granted case is not checked");
  } else {
    CHECK(granted == "recv: FIFO 80\nrecvUC: ");
  }
  // Refused (a child without privileges): CYCLONEDDS_URI is left as it was and the participant is made.
  const std::string refused = in_child([] {
    // The configuration's text, read as root: nobody may not reach the file (a CI's clone in a 0700 folder).
    node::use_default_dds_config();
    const std::string uri = std::getenv("CYCLONEDDS_URI");
    std::ifstream file(uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri);
    const std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (xml.empty()) _exit(5);
    setenv("CYCLONEDDS_URI", xml.c_str(), 1);
    drop_privileges();
    const std::string before = std::getenv("CYCLONEDDS_URI");
    const bool used = node::use_dds_receive_realtime(fifo80());
    const bool same = before == std::getenv("CYCLONEDDS_URI");
    dds::DomainParticipant p(kQuietDomain);
    (void)named_thread_policies("recv");
    return std::to_string(used) + std::to_string(same) + " FIFO threads: " + std::to_string(fifo_threads());
  });
  CHECK(refused == "01 FIFO threads: 0");
}

TEST_CASE("stack.lockstep_cpu: shared by default, any on request, anything else names the key", "[realtime][config]") {
  CHECK(io::load_run_config("fault1").stack.lockstep_cpu == io::LockstepCpu::kShared);
  const io::RunConfig rc = io::load_run_config_from_string("stack:\n  lockstep_cpu: any\n", "ls.yaml");
  CHECK(rc.stack.lockstep_cpu == io::LockstepCpu::kAny);
  CHECK(io::to_yaml(rc).find("\n  lockstep_cpu: any\n") != std::string::npos);
  try {
    (void)io::load_run_config_from_string("stack:\n  lockstep_cpu: 3\n", "ls.yaml");
    FAIL("lockstep_cpu: 3 was accepted");
  } catch (const io::ConfigError& e) {
    CHECK(e.file() == "ls.yaml");
    CHECK(e.key() == "stack.lockstep_cpu");
    CHECK_THAT(e.reason(), Catch::Contains("shared") && Catch::Contains("any"));
  }
}

TEST_CASE("share_lockstep_cpu: CPU (domain mod n) of the mask for the caller and every thread a participant starts "
          "after", "[realtime]") {
  if (std::thread::hardware_concurrency() < 2) {
    WARN("one CPU: nothing to share");
    return;
  }
  // In a child: the test process keeps its mask. Two CPUs of its own first, so the pick is known.
  const auto two_cpus = [] {
    cpu_set_t two;
    CPU_ZERO(&two);
    CPU_SET(0, &two);
    CPU_SET(1, &two);
    return sched_setaffinity(0, sizeof two, &two) == 0;
  };
  // Domain 7: the second of the two CPUs, for the caller and for every thread Cyclone starts after it.
  const std::string odd = in_child([&] {
    if (!two_cpus()) return std::string("no two CPUs");
    const node::LockstepCpuOutcome o = node::share_lockstep_cpu(io::LockstepCpu::kShared, 7);
    dds::DomainParticipant p(kQuietDomain);
    (void)named_thread_policies("recvUC");  // the receive thread is up
    return std::to_string(o.cpu) + " caller " + cpus_of(0) + " others " + other_threads_cpus() + " / " + o.message;
  });
  CHECK(odd == "1 caller 1 others 1 / lockstep: every thread on CPU 1, shared with the other end of the lockstep "
               "pair (stack.lockstep_cpu shared; CPU 2 of 2 by domain 7)");
  // Domain 218: the first; a stack on another domain takes another CPU.
  const std::string even = in_child([&] {
    if (!two_cpus()) return std::string("no two CPUs");
    const node::LockstepCpuOutcome o = node::share_lockstep_cpu(io::LockstepCpu::kShared, 218);
    dds::DomainParticipant p(kQuietDomain);
    (void)named_thread_policies("recvUC");
    return std::to_string(o.cpu) + " caller " + cpus_of(0) + " others " + other_threads_cpus();
  });
  CHECK(even == "0 caller 0 others 0");
  // any: the mask stays as it was, for the caller and Cyclone's threads.
  const std::string any = in_child([] {
    const std::string before = cpus_of(0);
    const node::LockstepCpuOutcome o = node::share_lockstep_cpu(io::LockstepCpu::kAny, 7);
    dds::DomainParticipant p(kQuietDomain);
    (void)named_thread_policies("recvUC");
    return std::to_string(o.cpu) + (cpus_of(0) == before && other_threads_cpus() == before ? " unchanged" : " changed");
  });
  CHECK(any == "-1 unchanged");
  // A mask of one CPU is already shared: that CPU, with nothing to set, whatever the domain.
  const std::string one = in_child([] {
    cpu_set_t only;
    CPU_ZERO(&only);
    CPU_SET(1, &only);
    if (sched_setaffinity(0, sizeof only, &only) != 0) return std::string("no CPU 1");
    return std::to_string(node::share_lockstep_cpu(io::LockstepCpu::kShared, 218).cpu) + " " + cpus_of(0);
  });
  CHECK(one == "1 1");
}

}  // namespace auv
