// The one factory table of methods: each layer registers its own, in layer order.
#include "app/integrators.h"

#include "mdlc/mdlc_integrator.h"
#include "recon/methods.h"

namespace mdlc::app {

const integrator::MethodTable& methodTable() {
    static const integrator::MethodTable table = [] {
        integrator::MethodTable t;
        integrator::registerCoreMethods(t);
        md::registerMdlcMethods(t);
        recon::registerReconMethods(t);
        return t;
    }();
    return table;
}

}  // namespace mdlc::app
