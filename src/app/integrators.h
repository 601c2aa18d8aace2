#pragma once
#include "integrator/method.h"

namespace mdlc::app {
/// The one factory table of methods: each layer registers its own, in layer order (core, mdlc,
/// recon). Built once; shared by the program, the tests and the benchmarks.
const integrator::MethodTable& methodTable();
}  // namespace mdlc::app
