#include "runners.hpp"

#include <cstdlib>

namespace vse::bench {

std::vector<BenchmarkDef> allBenchmarks() {
  std::vector<BenchmarkDef> out;
  // Runner<Filter> for the six techniques in one scalar type, named prefix/technique/scalar.
  auto per_technique = [&]<template <typename> class Runner, typename T>(const char* prefix,
                                                                         const char* scalar) {
    for (const estimator::Technique t : estimator::kAllTechniques) {
      estimator::withTechnique<T>(t, [&]<typename Filter>() {
        out.push_back(makeBenchmark<Runner<Filter>>(std::string(prefix) + "/" +
                                                    std::string(t.name()) + "/" + scalar));
      });
    }
  };
  per_technique.template operator()<StepRunner, double>("step", "double");
  per_technique.template operator()<StepRunner, float>("step", "float");
  per_technique.template operator()<ExactInputsStepRunner, double>("step-exact-inputs", "double");
  per_technique.template operator()<StiffnessStepRunner, double>("step-stiffness", "double");
  per_technique.template operator()<LowestFrictionStepRunner, double>("step-lowest-friction",
                                                                      "double");
  out.push_back(makeBenchmark<ModelRunner<double>>("model/double"));
  out.push_back(makeBenchmark<ModelRunner<float>>("model/float"));
  per_technique.template operator()<LoopRunner, double>("loop", "double");
  per_technique.template operator()<LoopRunner, float>("loop", "float");
  per_technique.template operator()<ImuOrTimeoutLoopRunner, double>("loop-imu-or-timeout",
                                                                    "double");
  per_technique.template operator()<ImuOrTimeoutLoopRunner, float>("loop-imu-or-timeout", "float");
  out.push_back(
      makeBenchmark<DynamicEkfRunner>("baseline/dynamic-EKF/double", Allocations::kCounted));
  // vse-bench's own test of the allocation check (tests/CMakeLists.txt), not a measurement.
  if (std::getenv("VSE_BENCH_SELFTEST") != nullptr) {
    out.push_back(makeBenchmark<AllocatingRunner>("selftest/allocates"));
  }
  return out;
}

}  // namespace vse::bench
