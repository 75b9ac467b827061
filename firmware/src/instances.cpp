// Explicit instantiation of all six techniques in both scalar types (declared extern in
// techniques.hpp), built with -fno-exceptions -fno-rtti (see CMakeLists.txt): the core must
// compile as an ECU builds it.
#include "vse/estimator/techniques.hpp"

namespace vse::estimator {

template class Ekf<float, model::SingleTrackModel, FixedNoise>;
template class Ekf<float, model::SingleTrackModel, CovarianceMatching>;
template class Ekf<float, model::SingleTrackModel, MaximumLikelihood>;
template class Ukf<float, model::SingleTrackModel, FixedNoise>;
template class Ukf<float, model::SingleTrackModel, CovarianceMatching>;
template class Ukf<float, model::SingleTrackModel, MaximumLikelihood>;
template class Ekf<double, model::SingleTrackModel, FixedNoise>;
template class Ekf<double, model::SingleTrackModel, CovarianceMatching>;
template class Ekf<double, model::SingleTrackModel, MaximumLikelihood>;
template class Ukf<double, model::SingleTrackModel, FixedNoise>;
template class Ukf<double, model::SingleTrackModel, CovarianceMatching>;
template class Ukf<double, model::SingleTrackModel, MaximumLikelihood>;

}  // namespace vse::estimator
