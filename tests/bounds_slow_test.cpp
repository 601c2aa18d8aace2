// The big run of tests/bounds_test.cpp (ctest label "slow"): the same randomised trials that
// the light-cut error bounds are conservative, with 10× as many trials and other seeds.
// Suites are suffixed "Slow" so that ctest names stay distinct from the unit run's.
//
//   ctest --test-dir build -L slow -R Bounds        (about 10× the unit run's ~6 s)

#define MDLC_BOUNDS_TRIAL_SCALE 10
#define MDLC_BOUNDS_SUITE(name) name##Slow
#include "bounds_test.cpp"
