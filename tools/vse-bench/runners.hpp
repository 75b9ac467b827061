// What each benchmark times, as a runner with a fixed set-up and one iteration `run(k)`, so the
// Google Benchmark mode, the instruction-count mode (callgrind) and the latency-distribution
// mode all time exactly the same code.
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "dynamic_ekf.hpp"
#include "sensor_frames.hpp"
#include "vse/app/firmware_loop.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/hal/memory_bus.hpp"

namespace vse::bench {

// The default tunables, with the adaptive techniques adapting Q and R as the paper does (the
// costlier form, and the one table 11's comparison is about; by default they adapt Q only).
inline estimator::FilterConfig benchConfig() {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.adapt_measurement_noise = true;
  return c;
}
// Without the input-noise term (FilterConfig::input_noise), as the paper, so that its cost can
// be read off.
inline estimator::FilterConfig exactInputsConfig() {
  estimator::FilterConfig c = benchConfig();
  c.input_noise = {0.0, 0.0};
  return c;
}
// With the stiffness-uncertainty term (FilterConfig::stiffness_uncertainty, off by default).
inline estimator::FilterConfig stiffnessConfig() {
  estimator::FilterConfig c = benchConfig();
  c.stiffness_uncertainty = 0.05;
  return c;
}
// The same, allowing for a road as slippery as 0.4 (FilterConfig::lowest_friction, off by default).
inline estimator::FilterConfig lowestFrictionConfig() {
  estimator::FilterConfig c = stiffnessConfig();
  c.lowest_friction = 0.4;
  return c;
}

// One estimator step: predict + update + adaptation + gating + status.
template <typename Filter, estimator::FilterConfig (*kConfig)()>
struct StepRunnerOf {
  using T = typename Filter::Scalar;
  Filter filter{kConfig()};
  std::vector<typename Filter::Input> u;
  std::vector<typename Filter::Measurement> y;
  StepRunnerOf() {
    for (const Sample& s : samples()) {
      u.emplace_back(T(s.delta), T(s.ax));
      typename Filter::Measurement m;
      m.value << T(s.vx), T(s.r), T(s.ay);
      m.present = 0b111;
      y.push_back(m);
    }
  }
  void run(std::size_t k) {
    const std::size_t i = k % u.size();
    benchmark::DoNotOptimize(filter.step(u[i], y[i]));
  }
};

template <typename Filter>
using StepRunner = StepRunnerOf<Filter, benchConfig>;
template <typename Filter>
using ExactInputsStepRunner = StepRunnerOf<Filter, exactInputsConfig>;
template <typename Filter>
using StiffnessStepRunner = StepRunnerOf<Filter, stiffnessConfig>;
template <typename Filter>
using LowestFrictionStepRunner = StepRunnerOf<Filter, lowestFrictionConfig>;

// The model alone: context (sin/cos of delta), f, F, h, H.
template <typename T>
struct ModelRunner {
  using Model = model::SingleTrackModel<T>;
  Model model{model::paperVehicle(), model::ModelOptions{}};
  std::vector<typename Model::Input> u;
  std::vector<typename Model::State> x;
  ModelRunner() {
    for (const Sample& s : samples()) {
      u.emplace_back(T(s.delta), T(s.ax));
      typename Model::State xs;
      xs << T(s.vx), T(0.3 * s.r), T(s.r), T(800), T(600);
      x.push_back(xs);
    }
  }
  void run(std::size_t k) {
    const std::size_t i = k % u.size();
    const auto ctx = model.context(u[i], x[i](0), model::LateralMode::kDynamic);
    auto xn = model.transition(ctx, x[i], T(0.01));
    auto F = model.transitionJacobian(ctx, x[i], T(0.01));
    auto h = model.measure(ctx, xn);
    auto H = model.measurementJacobian(ctx, xn);
    benchmark::DoNotOptimize(xn);
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(h);
    benchmark::DoNotOptimize(H);
  }
};

// One firmware loop iteration on the in-memory bus: the three sensor frames in (decode, E2E
// check, latch), a step, the five output frames encoded, protected and sent. The car's frames
// are encoded before timing; the test side's queue handling (inject, take) is inside. The
// periodic loop's cycle 5 ms after the frames, or (kTrigger kImuFrameOrTimeout) the IMU-aligned
// loop's pump as the IMU frame arrives, which also checks the IMU's deadline.
template <typename Filter, app::StepTrigger kTrigger>
struct BasicLoopRunner {
  using Bus = hal::MemoryBus<16>;
  Bus bus;
  hal::ManualClock clock;
  app::FirmwareLoop<Bus, hal::ManualClock, Filter> loop{
      bus, clock, loopConfig(), benchConfig(), {}};
  static app::LoopConfig loopConfig() {
    app::LoopConfig c;
    c.trigger = kTrigger;
    return c;
  }
  std::vector<hal::CanFrame> frames;  // 3 per sample
  BasicLoopRunner() {
    tools::SensorFrameEncoder car;
    for (const Sample& s : samples()) {
      frames.push_back(car.steering(s.handwheel));
      frames.push_back(car.speed(s.vx));
      frames.push_back(car.imu(s.r, s.ay, s.ax));
    }
  }
  void run(std::size_t k) {
    const std::size_t i = 3 * (k % (frames.size() / 3));
    const std::int64_t t = static_cast<std::int64_t>(k) * 10'000'000;
    bus.inject(frames[i], t);
    bus.inject(frames[i + 1], t + 300'000);
    bus.inject(frames[i + 2], t + 600'000);
    if constexpr (kTrigger == app::StepTrigger::kImuFrameOrTimeout) {
      clock.sleepUntil(t + 600'000);
      loop.pumpWithTimeout();
    } else {
      clock.sleepUntil(t + 5'000'000);
      loop.cycle();
    }
    hal::CanFrame f;
    while (bus.takeSent(f)) benchmark::DoNotOptimize(f);
  }
};

// Aliases of one parameter, which clang 14 takes as template template arguments.
template <typename Filter>
using LoopRunner = BasicLoopRunner<Filter, app::StepTrigger::kPeriodic>;
template <typename Filter>
using ImuOrTimeoutLoopRunner = BasicLoopRunner<Filter, app::StepTrigger::kImuFrameOrTimeout>;

// A runner that allocates, for vse-bench's own test that the allocation check works.
struct AllocatingRunner {
  void run(std::size_t k) {
    void* volatile p = std::malloc(16 + k % 8);
    std::free(p);
  }
};

// The dynamic-size baseline.
struct DynamicEkfRunner {
  DynamicEkf filter{estimator::defaultConfig()};
  std::vector<Eigen::VectorXd> y;
  DynamicEkfRunner() {
    for (const Sample& s : samples()) {
      Eigen::VectorXd m(3);
      m << s.vx, s.r, s.ay;
      y.push_back(m);
    }
  }
  void run(std::size_t k) {
    const std::size_t i = k % y.size();
    filter.step(samples()[i].delta, samples()[i].ax, y[i]);
    benchmark::DoNotOptimize(filter.state().data());
  }
};

// Heap allocations so far in this process (tools/common/allocation_counter.hpp).
long allocationCount();

// A benchmark's three ways to run: under Google Benchmark (an allocation in the timed loop
// fails it), a fixed number of iterations (for callgrind), and timed one by one (latency).
struct BenchmarkDef {
  std::string name;
  std::function<void(benchmark::State&)> bench;
  std::function<void(std::size_t)> count;
  std::function<void(std::size_t, std::vector<std::int64_t>&)> latency;
};

// Whether a benchmark may allocate in its timed loop: only the dynamic-size baseline does, and
// it reports its allocations per iteration instead of failing.
enum class Allocations : bool { kForbidden, kCounted };

template <typename R>
BenchmarkDef makeBenchmark(std::string name, Allocations allocations = Allocations::kForbidden) {
  BenchmarkDef d;
  d.name = std::move(name);
  d.bench = [allocations](benchmark::State& state) {
    auto r = std::make_unique<R>();
    std::size_t k = 0;
    for (int i = 0; i < 1000; ++i) r->run(k++);  // warm up: caches, first-step branches
    const long before = allocationCount();
    for (auto _ : state) r->run(k++);
    const long allocated = allocationCount() - before;
    if (allocations == Allocations::kCounted) {
      state.counters["allocs_per_iteration"] =
          static_cast<double>(allocated) / static_cast<double>(state.iterations());
    } else if (allocated != 0) {
      state.SkipWithError("heap allocation in the timed region");
    }
  };
  d.count = [](std::size_t n) {
    auto r = std::make_unique<R>();
    for (std::size_t k = 0; k < n; ++k) r->run(k);
  };
  d.latency = [](std::size_t n, std::vector<std::int64_t>& ns) {
    auto r = std::make_unique<R>();
    ns.resize(n);
    for (std::size_t k = 0; k < 1000; ++k) r->run(k);
    for (std::size_t k = 0; k < n; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      r->run(k + 1000);
      const auto t1 = std::chrono::steady_clock::now();
      ns[k] = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
    }
  };
  return d;
}

// Every benchmark, in the order of the tables in docs/benchmarks.md.
std::vector<BenchmarkDef> allBenchmarks();

}  // namespace vse::bench
