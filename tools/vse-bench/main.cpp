// vse-bench: per-step latency of every technique (float and double), the model alone, the
// firmware loop iteration and a dynamic-size baseline. See --help.
#include <benchmark/benchmark.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "runners.hpp"

long vse::bench::allocationCount() {
  return vse::tools::allocationCount();
}

namespace {

constexpr const char* kUsage = R"(usage: vse-bench [Google Benchmark options]
       vse-bench --list
       vse-bench --count NAME ITERATIONS
       vse-bench --latency NAME [--iterations N] [--cpu C] [--histogram FILE.csv]

Without a mode: runs every benchmark under Google Benchmark and prints the table (median of
--benchmark_repetitions with --benchmark_report_aggregates_only=true; tools/bench.sh does this).
A heap allocation inside a timed loop makes that benchmark report an error.
  --list       the benchmark names
  --count      runs NAME exactly ITERATIONS times and nothing else (for callgrind: the difference
               of two counts divided by the difference of iterations is the cost of one;
               tools/callgrind.sh)
  --latency    times ITERATIONS (default 1,000,000) consecutive iterations one by one, pinned to
               CPU C (default 1) with memory locked, and prints p50, p99, p99.9 and max; with
               --histogram writes "ns,count" for plotting (tools/plot_latency.py)
)";

const vse::bench::BenchmarkDef* find(const std::vector<vse::bench::BenchmarkDef>& all,
                                     const std::string& name) {
  for (const auto& d : all) {
    if (d.name == name) return &d;
  }
  std::fprintf(stderr, "vse-bench: no benchmark '%s' (see --list)\n", name.c_str());
  return nullptr;
}

int latency(const vse::bench::BenchmarkDef& d, std::size_t n, int cpu, const char* histogram) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    std::fprintf(stderr, "vse-bench: cannot pin to CPU %d: %s\n", cpu, std::strerror(errno));
    return 1;
  }
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  std::vector<std::int64_t> ns;
  d.latency(n, ns);
  std::vector<std::int64_t> sorted = ns;
  std::sort(sorted.begin(), sorted.end());
  auto pct = [&](double p) {
    return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(p * sorted.size()))];
  };
  // The cost of reading the clock twice, measured the same way, so it can be subtracted.
  std::vector<std::int64_t> empty(100000);
  for (auto& e : empty) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto t1 = std::chrono::steady_clock::now();
    e = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  }
  std::sort(empty.begin(), empty.end());
  std::printf(
      "%s: %zu iterations on CPU %d%s: p50 %lld ns, p99 %lld ns, p99.9 %lld ns, max %lld "
      "ns (timer overhead p50 %lld ns, included)\n",
      d.name.c_str(), n, cpu, locked ? ", memory locked" : "", static_cast<long long>(pct(0.5)),
      static_cast<long long>(pct(0.99)), static_cast<long long>(pct(0.999)),
      static_cast<long long>(sorted.back()), static_cast<long long>(empty[empty.size() / 2]));
  if (histogram != nullptr) {
    std::FILE* f = std::fopen(histogram, "w");
    if (f == nullptr) {
      std::fprintf(stderr, "vse-bench: cannot write %s\n", histogram);
      return 1;
    }
    std::fprintf(f, "ns,count\n");
    for (std::size_t i = 0; i < sorted.size();) {
      std::size_t j = i;
      while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
      std::fprintf(f, "%lld,%zu\n", static_cast<long long>(sorted[i]), j - i);
      i = j;
    }
    std::fclose(f);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto all = vse::bench::allBenchmarks();
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const auto& d : all) std::printf("%s\n", d.name.c_str());
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "--count") == 0) {
    if (argc != 4) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    const auto* d = find(all, argv[2]);
    if (d == nullptr) return 2;
    d->count(static_cast<std::size_t>(std::strtoull(argv[3], nullptr, 10)));
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "--latency") == 0) {
    if (argc < 3) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    const auto* d = find(all, argv[2]);
    if (d == nullptr) return 2;
    std::size_t n = 1'000'000;
    int cpu = 1;
    const char* histogram = nullptr;
    for (int i = 3; i + 1 < argc; i += 2) {
      if (std::strcmp(argv[i], "--iterations") == 0) {
        n = std::strtoull(argv[i + 1], nullptr, 10);
      } else if (std::strcmp(argv[i], "--cpu") == 0) {
        cpu = std::atoi(argv[i + 1]);
      } else if (std::strcmp(argv[i], "--histogram") == 0) {
        histogram = argv[i + 1];
      } else {
        std::fprintf(stderr, "vse-bench: unknown option '%s'\n", argv[i]);
        return 2;
      }
    }
    if (n == 0) return 2;
    return latency(*d, n, cpu, histogram);
  }
  for (const auto& d : all) benchmark::RegisterBenchmark(d.name.c_str(), d.bench);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
