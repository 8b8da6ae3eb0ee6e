#include "fem/run.h"

namespace rockcreep::fem {

Result run(const Config &config, Observer &) {
  validate(config);
  throw std::logic_error("fem::run: the cylinder problem is not built yet");
}

}  // namespace rockcreep::fem
