// mdlc_recon: reconstruction cuts live here (coarse grid, anchor cuts, reconstruction traversal).
namespace mdlc::recon {
const char* libraryName() {
    return "mdlc_recon";
}
}  // namespace mdlc::recon
