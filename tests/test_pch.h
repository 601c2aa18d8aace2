// The precompiled header of the test executables (tests/CMakeLists.txt): what most test files
// include from outside the project (gtest, the standard library, GLM, JSON, TBB), parsed once per
// executable instead of once per file. Nothing of mdlc's own: a project header here would be
// visible to every test file and change its name lookup. Every test file still includes what it
// uses; this header only makes that cheaper.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/task_arena.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
