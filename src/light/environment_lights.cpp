// Median-cut environment light points (Debevec 2005, "A Median Cut Algorithm for Light Probe
// Sampling"), over luminance × solid angle. See environment_lights.h for the rules.
#include "light/environment_lights.h"

#include <cmath>
#include <cstdint>

namespace mdlc::light {

double environmentPixelSolidAngle(int y, int width, int height) {
    // Δω = ∫_row ∫_column sin θ dθ dφ = (2π/W) (cos θ_y − cos θ_{y+1}),  θ_y = y π / H.
    const double pi = 3.14159265358979323846;
    const double t0 = pi * y / height, t1 = pi * (y + 1) / height;
    return 2.0 * pi / width * (std::cos(t0) - std::cos(t1));
}

namespace {

/// Summed-area table of the pixel power p(x, y) = luminance(L) · Δω(y):
/// S(x, y) = Σ_{x' < x, y' < y} p(x', y'), (W+1) × (H+1) entries, so that
/// P([x0,x1) × [y0,y1)) = S(x1,y1) − S(x0,y1) − S(x1,y0) + S(x0,y0).
class PowerTable {
  public:
    explicit PowerTable(const render::Environment& env) : w_(env.width()), h_(env.height()) {
        s_.assign(static_cast<size_t>(w_ + 1) * (h_ + 1), 0.0);
        for (int y = 0; y < h_; ++y) {
            const double dw = environmentPixelSolidAngle(y, w_, h_);
            double row = 0.0;  // Σ_{x' < x} p(x', y)
            for (int x = 0; x < w_; ++x) {
                const double p = static_cast<double>(env.pixel(x, y).luminance()) * dw;
                row += p;
                lit_ += p > 0.0;
                at(x + 1, y + 1) = at(x + 1, y) + row;
            }
        }
    }
    /// Pixels of non-zero power.
    int64_t litPixels() const { return lit_; }
    double power(int x0, int y0, int x1, int y1) const {
        return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
    }

  private:
    double& at(int x, int y) { return s_[static_cast<size_t>(y) * (w_ + 1) + x]; }
    double at(int x, int y) const { return s_[static_cast<size_t>(y) * (w_ + 1) + x]; }
    int w_, h_;
    int64_t lit_ = 0;
    std::vector<double> s_;
};

struct Pending {
    int x0, y0, x1, y1;
    int64_t lights;  ///< budget of the region
    double power;
};

/// The cut c in [lo+1, hi−1] (a pixel boundary) whose prefix power prefix(c) is nearest target;
/// prefix is non-decreasing (pixel powers are >= 0), so a binary search finds it.
template <class Prefix>
int nearestCut(int lo, int hi, double target, const Prefix& prefix) {
    int a = lo + 1, b = hi - 1;  // smallest c in [a, b] with prefix(c) >= target
    while (a < b) {
        int mid = a + (b - a) / 2;
        if (prefix(mid) >= target)
            b = mid;
        else
            a = mid + 1;
    }
    int c = a;
    if (c > lo + 1 && std::abs(prefix(c - 1) - target) <= std::abs(prefix(c) - target)) --c;
    return c;
}

/// The leaf's light: E = Σ L·Δω (RGB); direction = −(unit power-weighted mean of its pixel
/// directions) = the way the light travels. The mean is summed in the map's own frame
/// (d = (sin θ sin φ, cos θ, sin θ cos φ) at the pixel centres) and then rotated with the
/// environment: the rotation about +Y is linear, so it maps the mean of the directions to the
/// mean of the rotated directions.
EnvironmentRegion makeRegion(const render::Environment& env, const Pending& r,
                             const std::vector<double>& dw, const std::vector<double>& sinPhi,
                             const std::vector<double>& cosPhi, const vec3& ex, const vec3& ez,
                             int64_t& pixelReads) {
    const int h = env.height();
    const double pi = 3.14159265358979323846;
    double e[3] = {0, 0, 0}, m[3] = {0, 0, 0}, wsum = 0;
    for (int y = r.y0; y < r.y1; ++y) {
        const double theta = pi * (y + 0.5) / h;
        const double st = std::sin(theta), ct = std::cos(theta);
        pixelReads += r.x1 - r.x0;
        for (int x = r.x0; x < r.x1; ++x) {
            const Rgb l = env.pixel(x, y);
            const double p = static_cast<double>(l.luminance()) * dw[y];
            for (int c = 0; c < 3; ++c) e[c] += static_cast<double>(l[c]) * dw[y];
            m[0] += p * st * sinPhi[x];
            m[1] += p * ct;
            m[2] += p * st * cosPhi[x];
            wsum += p;
        }
    }
    EnvironmentRegion out;
    out.x0 = r.x0, out.y0 = r.y0, out.x1 = r.x1, out.y1 = r.y1;
    out.power = wsum;
    out.light.irradiance =
        Rgb(static_cast<float>(e[0]), static_cast<float>(e[1]), static_cast<float>(e[2]));
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    vec3 toSky;
    if (len > 1e-6 * wsum) {
        // World direction of the map-frame mean: m_x·ex + m_y·(+Y) + m_z·ez.
        toSky = static_cast<float>(m[0] / len) * ex +
                vec3(0.f, static_cast<float>(m[1] / len), 0.f) +
                static_cast<float>(m[2] / len) * ez;
        toSky = glm::normalize(toSky);
    } else {
        // The directions cancel (a region wrapping most of the sphere, e.g. count = 1 on a
        // uniform map): any direction is as good; take the region's centre.
        toSky =
            env.direction(0.5f * (r.x0 + r.x1) / env.width(), 0.5f * (r.y0 + r.y1) / env.height());
    }
    out.light.direction = -toSky;
    return out;
}

/// Largest budget tried: far more than any map has pixels.
constexpr int64_t kMaxBudget = int64_t(1) << 40;

/// The recursive median cut at budget `budget`; calls leaf(region) for every region with power
/// (above eps), depth first, lower half first (a deterministic order).
template <class Leaf>
void cutRegions(const PowerTable& table, int w, int h, int64_t budget, double eps,
                MedianCutStats& stats, Leaf&& leaf) {
    const double pi = 3.14159265358979323846;
    std::vector<Pending> stack;
    const double total = table.power(0, 0, w, h);
    ++stats.cutPasses;
    if (!(total > eps) || budget <= 0) return;
    stack.push_back({0, 0, w, h, budget, total});
    while (!stack.empty()) {
        const Pending r = stack.back();
        stack.pop_back();
        const int nx = r.x1 - r.x0, ny = r.y1 - r.y0;
        if (r.lights <= 1 || (nx == 1 && ny == 1)) {
            leaf(r);
            continue;
        }
        // Longer angular side: longitude extent × sin θ_centre against latitude extent.
        const double lon = nx * (2.0 * pi / w) * std::sin(pi * 0.5 * (r.y0 + r.y1) / h);
        const double lat = ny * (pi / h);
        const bool alongX = ny == 1 || (nx > 1 && lon > lat);

        // Cut at the power fraction ⌊k/2⌋/k.
        ++stats.splits;
        const int64_t kLow = r.lights / 2;
        const double target = r.power * static_cast<double>(kLow) / static_cast<double>(r.lights);
        Pending a = r, b = r;
        if (alongX) {
            const int c = nearestCut(r.x0, r.x1, target, [&](int cx) {
                ++stats.cutProbes;
                return table.power(r.x0, r.y0, cx, r.y1);
            });
            a.x1 = b.x0 = c;
        } else {
            const int c = nearestCut(r.y0, r.y1, target, [&](int cy) {
                ++stats.cutProbes;
                return table.power(r.x0, r.y0, r.x1, cy);
            });
            a.y1 = b.y0 = c;
        }
        // Table differences carry rounding noise of ~1e-16 of the total: "no power" is below
        // 1e-13 of the total (such a half is dropped; the energy lost is at most that).
        a.power = std::max(0.0, table.power(a.x0, a.y0, a.x1, a.y1));
        b.power = std::max(0.0, table.power(b.x0, b.y0, b.x1, b.y1));
        const bool aLit = a.power > eps, bLit = b.power > eps;
        // Lights by the halves' actual power: k₁ = round(k·P₁/P), at least 1 for a half with
        // power, none for a half without.
        const double fa = a.power / std::max(a.power + b.power, 1e-300);
        int64_t ka = std::llround(static_cast<double>(r.lights) * fa);
        const int64_t loA = aLit ? 1 : 0;
        const int64_t hiA = bLit ? r.lights - 1 : r.lights;
        ka = std::clamp(ka, loA, hiA);
        a.lights = ka;
        b.lights = r.lights - ka;
        if (b.lights > 0 && bLit) stack.push_back(b);
        if (a.lights > 0 && aLit) stack.push_back(a);
    }
}

}  // namespace

std::vector<EnvironmentRegion> medianCutEnvironment(const render::Environment& env, int count,
                                                    MedianCutStats* statsOut) {
    std::vector<EnvironmentRegion> out;
    const int w = env.width(), h = env.height();
    if (count <= 0 || w <= 0 || h <= 0) return out;
    const double pi = 3.14159265358979323846;
    const PowerTable table(env);
    MedianCutStats stats;
    stats.pixelReads = static_cast<int64_t>(w) * h;  // the table's

    std::vector<double> dw(h), sinPhi(w), cosPhi(w);
    for (int y = 0; y < h; ++y) dw[y] = environmentPixelSolidAngle(y, w, h);
    for (int x = 0; x < w; ++x) {
        const double phi = 2.0 * pi * (x + 0.5) / w;
        sinPhi[x] = std::sin(phi);
        cosPhi[x] = std::cos(phi);
    }
    // The rotated images of the map frame's +X (u = ¼ on the equator) and +Z (u = 0).
    const vec3 ex = env.direction(0.25f, 0.5f), ez = env.direction(0.f, 0.5f);

    const double total = table.power(0, 0, w, h);
    if (!(total > 0.0)) {
        if (statsOut) *statsOut = stats;
        return out;
    }
    const double eps = 1e-13 * total;

    // The budget actually placed: a region of one pixel destined for k > 1 lights (a sun
    // brighter than the power share of a light) becomes one light, so the cut at budget `count`
    // can give fewer lights. The budget is raised to the largest c >= count whose cut gives at
    // most `count` regions: steps c += count − regions(c) (each extra unit of budget adds at most
    // about one region, so this approaches count from below), then bisection if a step
    // overshoots. The regions stay of equal power P/c, except single pixels brighter than that.
    auto regionsFor = [&](int64_t c) {
        int64_t n = 0;
        cutRegions(table, w, h, c, eps, stats, [&](const Pending&) { ++n; });
        return n;
    };
    const int64_t want = count;
    int64_t lo = want, nLo = regionsFor(lo), hi = -1;
    if (nLo < want && table.litPixels() <= want) {
        lo = kMaxBudget;  // every lit pixel its own light
    } else {
        for (int run = 0; run < 64 && nLo < want; ++run) {
            if (hi >= 0 && hi - lo <= 1) break;
            const int64_t c = hi < 0 ? std::min(kMaxBudget, lo + (want - nLo)) : lo + (hi - lo) / 2;
            if (c == lo) break;
            const int64_t n = regionsFor(c);
            if (n > want) {
                hi = c;
            } else {
                lo = c;
                nLo = n;
            }
        }
    }
    out.reserve(static_cast<size_t>(count));
    cutRegions(table, w, h, lo, eps, stats, [&](const Pending& r) {
        EnvironmentRegion reg = makeRegion(env, r, dw, sinPhi, cosPhi, ex, ez, stats.pixelReads);
        if (reg.power > 0.0) out.push_back(reg);  // the table's rounding can leave 0-power
    });
    if (statsOut) *statsOut = stats;
    return out;
}

void makeEnvironmentLights(const render::Environment& env, int count,
                           std::vector<DirectionalLight>& out) {
    for (const EnvironmentRegion& r : medianCutEnvironment(env, count))
        if (!r.light.irradiance.isBlack()) out.push_back(r.light);
}

}  // namespace mdlc::light
