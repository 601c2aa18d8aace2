// The core layer's methods, registered in one place: one line per method.
#include "integrator/brute_force.h"
#include "integrator/lightcuts.h"
#include "integrator/method.h"

namespace mdlc::integrator {

void registerCoreMethods(MethodTable& table) {
    table.add(bruteForceMethod());
    table.add(lightcutsMethod());
}

}  // namespace mdlc::integrator
