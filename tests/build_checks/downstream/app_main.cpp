// A downstream program over the installed mdlc::app (and through it mdlc::recon, mdlc::md,
// mdlc::core): prints the number of integrators in the factory table.
#include <cstdio>

#include "app/integrators.h"

int main() {
    std::printf("mdlc::app: %zu integrators\n", mdlc::app::integratorTable().size());
    return 0;
}
