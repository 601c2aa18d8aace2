# Precompiled headers for the project's libraries (CI's build time, README "What CI runs").
#
# Nearly every file of src/, mdlc/ and recon/ includes the standard library, GLM, nlohmann::json
# (through core/stats.h and integrator/integrator.h) and TBB; parsing them costs 2-3 s of CPU per
# file at -O2, about as much as compiling the file itself. One precompiled header per library
# parses them once. It holds only headers from outside the project, so name lookup in mdlc's own
# files is unchanged, and every file still includes what it uses (MDLC_PCH=OFF builds without
# the header, which checks that). The tests have their own (tests/test_pch.h, with gtest).
option(MDLC_PCH "Build the libraries with a precompiled header of the external headers" ON)

set(MDLC_PCH_HEADERS
  <algorithm> <array> <cmath> <cstdint> <cstring> <functional> <limits> <memory> <optional>
  <string> <utility> <variant> <vector>
  <glm/glm.hpp> <glm/gtc/quaternion.hpp>
  <nlohmann/json.hpp>
  <tbb/parallel_for.h>)

# Gives `target` the precompiled header (when MDLC_PCH is ON).
function(mdlc_precompile target)
  if(MDLC_PCH)
    target_precompile_headers(${target} PRIVATE ${MDLC_PCH_HEADERS})
  endif()
endfunction()
