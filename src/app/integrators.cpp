// The one factory table of integrators: each layer contributes its entries, in layer order.
#include "app/integrators.h"

#include "mdlc/mdlc_integrator.h"

namespace mdlc::app {

std::vector<integrator::IntegratorEntry> integratorTable() {
    std::vector<integrator::IntegratorEntry> table = integrator::coreIntegrators();
    for (auto& e : md::integrators()) table.push_back(std::move(e));
    return table;
}

}  // namespace mdlc::app
