// Explicit instantiation of the step of all six techniques in both scalar types (declared
// extern in techniques.hpp), built with -fno-exceptions -fno-rtti (see CMakeLists.txt): the core
// must compile as an ECU builds it.
#include "vse/estimator/techniques.hpp"

namespace vse::estimator {

VSE_ESTIMATOR_FOR_EACH_INSTANCE(VSE_ESTIMATOR_STEP)

}  // namespace vse::estimator
