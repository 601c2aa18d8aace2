// The one factory table of integrators: each layer contributes its entries, in layer order.
#include "app/integrators.h"

namespace mdlc::app {

std::vector<integrator::IntegratorEntry> integratorTable() {
    std::vector<integrator::IntegratorEntry> table = integrator::coreIntegrators();
    return table;
}

}  // namespace mdlc::app
