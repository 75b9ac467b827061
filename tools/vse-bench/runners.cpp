#include "runners.hpp"

namespace vse::bench {

std::vector<BenchmarkDef> allBenchmarks() {
  std::vector<BenchmarkDef> out;
  auto add_techniques = [&]<typename T>(const char* scalar) {
    for (const estimator::Technique t : estimator::kAllTechniques) {
      estimator::withTechnique<T>(t, [&]<typename Filter>() {
        out.push_back(
            makeBenchmark<StepRunner<Filter>>("step/" + std::string(t.name()) + "/" + scalar));
      });
    }
  };
  add_techniques.template operator()<double>("double");
  add_techniques.template operator()<float>("float");
  out.push_back(makeBenchmark<ModelRunner<double>>("model/double"));
  out.push_back(makeBenchmark<ModelRunner<float>>("model/float"));
  auto add_loops = [&]<typename T>(const char* scalar) {
    for (const estimator::Technique t : estimator::kAllTechniques) {
      estimator::withTechnique<T>(t, [&]<typename Filter>() {
        out.push_back(
            makeBenchmark<LoopRunner<Filter>>("loop/" + std::string(t.name()) + "/" + scalar));
      });
    }
  };
  add_loops.template operator()<double>("double");
  add_loops.template operator()<float>("float");
  out.push_back(makeBenchmark<DynamicEkfRunner>("baseline/dynamic-EKF/double"));
  return out;
}

}  // namespace vse::bench
