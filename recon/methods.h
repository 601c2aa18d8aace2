#pragma once
// The reconstruction-cuts layer's methods (Walter et al. 2005, §5), registered in one place.

#include "integrator/method.h"

namespace mdlc::recon {

/// Adds this layer's methods to the table (recon: reconstruction cuts, recon_integrator.h), one
/// line each.
void registerReconMethods(integrator::MethodTable& table);

}  // namespace mdlc::recon
