#pragma once
#include <vector>

#include "integrator/integrator.h"

namespace mdlc::app {
/// The one factory table of integrators: each layer contributes its entries, in layer order.
std::vector<integrator::IntegratorEntry> integratorTable();
}  // namespace mdlc::app
