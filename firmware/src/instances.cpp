// Explicit instantiation of the step of all six techniques in both scalar types (declared
// extern in techniques.hpp), built with -fno-exceptions -fno-rtti (see CMakeLists.txt): the core
// must compile as an ECU builds it.
#include "vse/estimator/techniques.hpp"

namespace vse::estimator {

VSE_ESTIMATOR_STEP(Ekf, float, FixedNoise);
VSE_ESTIMATOR_STEP(Ekf, float, CovarianceMatching);
VSE_ESTIMATOR_STEP(Ekf, float, MaximumLikelihood);
VSE_ESTIMATOR_STEP(Ukf, float, FixedNoise);
VSE_ESTIMATOR_STEP(Ukf, float, CovarianceMatching);
VSE_ESTIMATOR_STEP(Ukf, float, MaximumLikelihood);
VSE_ESTIMATOR_STEP(Ekf, double, FixedNoise);
VSE_ESTIMATOR_STEP(Ekf, double, CovarianceMatching);
VSE_ESTIMATOR_STEP(Ekf, double, MaximumLikelihood);
VSE_ESTIMATOR_STEP(Ukf, double, FixedNoise);
VSE_ESTIMATOR_STEP(Ukf, double, CovarianceMatching);
VSE_ESTIMATOR_STEP(Ukf, double, MaximumLikelihood);

}  // namespace vse::estimator
