#pragma once
// The reconstruction-cuts layer's methods (Walter et al. 2005, §5), registered in one place.

#include "integrator/method.h"

namespace mdlc::recon {

/// Adds this layer's methods to the table. The layer has none yet: reconstruction cuts are
/// planned (README), and their method is registered here, one line, when it lands.
void registerReconMethods(integrator::MethodTable& table);

}  // namespace mdlc::recon
