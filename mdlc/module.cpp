// mdlc_md: multidimensional lightcuts live here (gather trees, product-graph cuts); see issue 4.
namespace mdlc::md {
/// Library version tag; the integrators of this layer register through src/integrator/registry.
const char* libraryName() {
    return "mdlc_md";
}
}  // namespace mdlc::md
