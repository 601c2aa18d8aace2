#include "recon/methods.h"

namespace mdlc::recon {

void registerReconMethods(integrator::MethodTable&) {}

}  // namespace mdlc::recon
