# A downstream project of the installed mdlc package (build_checks.install builds and runs it;
# docs/install.md shows the same snippet).
cmake_minimum_required(VERSION 3.25)
project(mdlc_downstream LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(mdlc 0.1 CONFIG REQUIRED)
message(STATUS "mdlc ${mdlc_VERSION} from ${mdlc_DIR}")

add_executable(mdlc_downstream main.cpp)
target_link_libraries(mdlc_downstream PRIVATE mdlc::core)

# Every layer's exported target links: mdlc::app brings mdlc::recon, mdlc::md and mdlc::core.
add_executable(mdlc_downstream_app app_main.cpp)
target_link_libraries(mdlc_downstream_app PRIVATE mdlc::app)
