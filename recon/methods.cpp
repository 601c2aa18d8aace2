#include "recon/methods.h"

#include "recon/recon_integrator.h"

namespace mdlc::recon {

void registerReconMethods(integrator::MethodTable& table) {
    table.add(reconMethod());
}

}  // namespace mdlc::recon
