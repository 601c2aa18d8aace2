// build_checks.layer.include_compiles: the spellings the sources use compile through the
// per-library include roots (compiled with mdlc_app's include directories, not built by ALL).
#include "app/integrators.h"
#include "core/color.h"
#include "core/version.h"
#include "integrator/lightcuts.h"
#include "mdlc/mdlc_integrator.h"
#include "scene/gltf_loader.h"

static_assert(mdlc::kVersion[0] != '\0', "core/version.h: kVersion is empty");
static_assert(mdlc::kGitCommit[0] != '\0', "core/version.h: kGitCommit is empty");
