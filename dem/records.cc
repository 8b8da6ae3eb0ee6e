#include "dem/records.h"

namespace rockcreep::dem {

const char *to_string(CrackMode m) { return m == CrackMode::Tensile ? "tensile" : "shear"; }

}  // namespace rockcreep::dem
