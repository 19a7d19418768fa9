// frame_composer.cpp - the per-frame arithmetic, written as plain loops over preallocated rows
// (no OpenCV calls that might allocate).
#include "hal/sim/frame_composer.h"

#include <algorithm>
#include <cmath>

#include "hal/sim/sim_random.h"

namespace vl::sim {

namespace {

// Inverse normal CDF at the centres of 4096 equal-probability bins: a 12-bit random index gives
// a standard normal sample (truncated at 3.5 sigma, which 8-bit noise never notices).
struct NormalTable {
    float v[4096];
    NormalTable() {
        for (int i = 0; i < 4096; ++i) {
            const double p = (i + 0.5) / 4096.0;
            // Bisection on the CDF 0.5 * erfc(-x / sqrt 2): exact enough and done once.
            double lo = -6, hi = 6;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p)
                    lo = mid;
                else
                    hi = mid;
            }
            v[i] = static_cast<float>(0.5 * (lo + hi));
        }
    }
};
const NormalTable& normalTable() {
    static const NormalTable table;
    return table;
}

// xorshift64*: fast, and good enough for pixel noise.
struct Xorshift {
    uint64_t s;
    uint64_t next() {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        return s * 0x2545F4914F6CDD1Dull;
    }
};

// A CV_32F image as a pointer and a stride: the per-pixel lookups below stay free of
// cv::Mat's bookkeeping.
struct FloatImage {
    const float* data;
    int w, h;
    size_t stride; // floats per row
    explicit FloatImage(const cv::Mat& m)
        : data(m.ptr<float>(0))
        , w(m.cols)
        , h(m.rows)
        , stride(m.step1()) {}
};

inline float bilinear(const FloatImage& m, float x, float y) {
    x = std::clamp(x, 0.0f, static_cast<float>(m.w - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(m.h - 1));
    const int ix = std::min(static_cast<int>(x), m.w - 2),
              iy = std::min(static_cast<int>(y), m.h - 2);
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    const float* r0 = m.data + static_cast<size_t>(iy) * m.stride + static_cast<size_t>(ix);
    const float* r1 = r0 + m.stride;
    return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// Separable Gaussian passes with the radius a template parameter, so that the inner loops unroll
// and vectorise.
template <int R>
void blurRow(const float* s, float* o, int w, const float* k) {
    const int interiorEnd = std::max(R, w - R);
    for (int x = 0; x < std::min(R, w); ++x) {
        float acc = 0;
        for (int j = -R; j <= R; ++j)
            acc += k[j + R] * s[std::clamp(x + j, 0, w - 1)];
        o[x] = acc;
    }
    for (int x = R; x < interiorEnd; ++x) {
        float acc = 0;
        for (int j = -R; j <= R; ++j)
            acc += k[j + R] * s[x + j];
        o[x] = acc;
    }
    for (int x = std::max(interiorEnd, R); x < w; ++x) {
        float acc = 0;
        for (int j = -R; j <= R; ++j)
            acc += k[j + R] * s[std::clamp(x + j, 0, w - 1)];
        o[x] = acc;
    }
}

template <int R>
void blurImage(cv::Mat& image, cv::Mat& tmp, const float* k) {
    const int w = image.cols, h = image.rows;
    for (int y = 0; y < h; ++y)
        blurRow<R>(image.ptr<float>(y), tmp.ptr<float>(y), w, k);
    // Vertical: one pass per output row over the 2R+1 input rows (the tap loop unrolls).
    const float* rows[2 * R + 1];
    for (int y = 0; y < h; ++y) {
        for (int j = 0; j <= 2 * R; ++j)
            rows[j] = tmp.ptr<float>(std::clamp(y - R + j, 0, h - 1));
        float* o = image.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            float acc = 0;
            for (int j = 0; j <= 2 * R; ++j)
                acc += k[j] * rows[j][x];
            o[x] = acc;
        }
    }
}

// One output row of the vertical pass: the 2R+1 rows around y of `src`.
template <int R>
void blurColumnRow(const cv::Mat& src, int y, const float* k, float* o) {
    const float* rows[2 * R + 1];
    for (int j = 0; j <= 2 * R; ++j)
        rows[j] = src.ptr<float>(std::clamp(y - R + j, 0, src.rows - 1));
    for (int x = 0; x < src.cols; ++x) {
        float acc = 0;
        for (int j = 0; j <= 2 * R; ++j)
            acc += k[j] * rows[j][x];
        o[x] = acc;
    }
}

// Radius dispatch: the kernels are Gaussians of radius 0..8.
template <template <int> class Op, class... Args>
void withRadius(int radius, Args&&... args) {
    switch (radius) {
    case 0:
        return Op<0>::run(args...);
    case 1:
        return Op<1>::run(args...);
    case 2:
        return Op<2>::run(args...);
    case 3:
        return Op<3>::run(args...);
    case 4:
        return Op<4>::run(args...);
    case 5:
        return Op<5>::run(args...);
    case 6:
        return Op<6>::run(args...);
    case 7:
        return Op<7>::run(args...);
    default:
        return Op<8>::run(args...);
    }
}
template <int R>
struct RowOp {
    static void run(const float* s, float* o, int w, const float* k) { blurRow<R>(s, o, w, k); }
};
template <int R>
struct ColumnOp {
    static void run(const cv::Mat& src, int y, const float* k, float* o) {
        blurColumnRow<R>(src, y, k, o);
    }
};
template <int R>
struct ImageOp {
    static void run(cv::Mat& image, cv::Mat& tmp, const float* k) {
        if constexpr (R > 0)
            blurImage<R>(image, tmp, k);
    }
};

} // namespace

void FrameComposer::Kernel::set(double s) {
    if (s == sigma)
        return;
    sigma = s;
    radius = s <= 0.05 ? 0 : std::min(8, static_cast<int>(std::ceil(3 * s)));
    double sum = 0;
    for (int k = -radius; k <= radius; ++k) {
        const double v = radius == 0 ? 1.0 : std::exp(-0.5 * k * k / (s * s));
        w[static_cast<size_t>(k + radius)] = static_cast<float>(v);
        sum += v;
    }
    for (int k = 0; k <= 2 * radius; ++k)
        w[static_cast<size_t>(k)] = static_cast<float>(w[static_cast<size_t>(k)] / sum);
}

FrameComposer::FrameComposer(cv::Size cameraSize, cv::Size projectorSize)
    : cam_(cameraSize)
    , proj_(projectorSize) {
    tmp_.create(cam_, CV_32F);
    rest_.create(cam_, CV_32F);
    rowA_.resize(static_cast<size_t>(cam_.width));
    rowB_.resize(static_cast<size_t>(cam_.width));
    projector_.create(proj_, CV_32F);
    projTmp_.create(proj_, CV_32F);
    scatter_.create((proj_.height + 1) / 2, (proj_.width + 1) / 2, CV_32F);
    scatterTmp_.create(scatter_.size(), CV_32F);
    noise_.resize(static_cast<size_t>(cam_.width) + 5);
    (void)normalTable(); // build the table now, not in the first frame
}

void FrameComposer::lightRow(const ViewMaps& maps, int y, float led, float amb,
                             const ExposureRequest& request, bool projector, float* r) const {
    if (!request.warp) {
        const float* n = maps.nir.ptr<float>(y);
        const float* a = maps.ambient.ptr<float>(y);
        for (int x = 0; x < cam_.width; ++x)
            r[x] = led * n[x] + amb * a[x];
    } else {
        // Moved hand: the rest light (combined in compose()) looked up through the homography:
        // exact every 16 pixels, linear in between (a hand's motion homography is nearly affine;
        // the error is far below a thousandth of a pixel).
        const FloatImage rest(rest_);
        const cv::Matx33d& H = *request.warp;
        constexpr int kBlock = 16;
        const float maxX = static_cast<float>(cam_.width - 2);
        const float maxY = static_cast<float>(cam_.height - 2);
        for (int x0 = 0; x0 < cam_.width; x0 += kBlock) {
            const int x1 = std::min(x0 + kBlock, cam_.width);
            auto at = [&](int x) {
                const double w = H(2, 0) * x + H(2, 1) * y + H(2, 2);
                return cv::Point2f(static_cast<float>((H(0, 0) * x + H(0, 1) * y + H(0, 2)) / w),
                                   static_cast<float>((H(1, 0) * x + H(1, 1) * y + H(1, 2)) / w));
            };
            const cv::Point2f a = at(x0), b = at(x1);
            const float dx = (b.x - a.x) / static_cast<float>(x1 - x0);
            const float dy = (b.y - a.y) / static_cast<float>(x1 - x0);
            const bool inside = std::min(a.x, b.x) >= 0 && std::max(a.x, b.x) < maxX &&
                                std::min(a.y, b.y) >= 0 && std::max(a.y, b.y) < maxY;
            for (int x = x0; x < x1; ++x) {
                const float sx = a.x + dx * static_cast<float>(x - x0);
                const float sy = a.y + dy * static_cast<float>(x - x0);
                if (!inside) {
                    r[x] = bilinear(rest, sx, sy);
                    continue;
                }
                const int ix = static_cast<int>(sx), iy = static_cast<int>(sy);
                const float fx = sx - static_cast<float>(ix), fy = sy - static_cast<float>(iy);
                const float* p =
                    rest.data + static_cast<size_t>(iy) * rest.stride + static_cast<size_t>(ix);
                const float top = p[0] + fx * (p[1] - p[0]);
                const float bottom = p[rest.stride] + fx * (p[rest.stride + 1] - p[rest.stride]);
                r[x] = top + fy * (bottom - top);
            }
        }
    }
    if (!request.warp || !lightMovesWithHand(projector))
        addProjectorLight(maps, y, projector, r);
}

void FrameComposer::addProjectorLight(const ViewMaps& maps, int y, bool projector, float* r) const {
    if (projector) {
        addProjectorRow(maps, y, r);
    } else if (uniformProjector_ > 0) {
        const auto d = static_cast<float>(uniformProjector_);
        const float* g = maps.projGain.ptr<float>(y);
        const float* sg = maps.projScatterGain.ptr<float>(y);
        for (int x = 0; x < cam_.width; ++x)
            r[x] += d * (g[x] + sg[x]);
    }
}

bool FrameComposer::projectorLight(const ProjectorOptics& p, const Illumination& light) {
    // Accumulate every projector frame of the exposure, weighted by its share of the exposure,
    // as the camera's spectral response to it (0..1 of full white), plus the projector's black.
    double dark = 0;
    bool any = false;
    for (size_t i = 0; i < light.projectorCount && i < Illumination::kMaxProjectorFrames; ++i) {
        const ProjectorExposure& e = light.projector[i];
        if (e.fraction <= 0)
            continue;
        dark += e.fraction * p.blackLevel;
        if (!e.image || e.image->empty())
            continue;
        const cv::Mat& img = *e.image;
        if (img.type() != CV_8UC3 && img.type() != CV_8UC1)
            continue; // not a frame a projector could show (the daemon's are 8-bit BGR)
        const float scale = static_cast<float>(e.fraction * (1 - p.blackLevel) / 255.0);
        const auto wb = static_cast<float>(p.bgrResponse[0] * scale);
        const auto wg = static_cast<float>(p.bgrResponse[1] * scale);
        const auto wr = static_cast<float>(p.bgrResponse[2] * scale);
        const float wsum = wb + wg + wr;
        const bool colour = img.type() == CV_8UC3;
        if (img.size() == proj_) {
            for (int y = 0; y < proj_.height; ++y) {
                float* o = projector_.ptr<float>(y);
                const uint8_t* src = img.ptr<uint8_t>(y);
                if (colour) {
                    for (int x = 0; x < proj_.width; ++x, src += 3) {
                        const float v = wb * src[0] + wg * src[1] + wr * src[2];
                        o[x] = any ? o[x] + v : v;
                    }
                } else {
                    for (int x = 0; x < proj_.width; ++x) {
                        const float v = wsum * src[x];
                        o[x] = any ? o[x] + v : v;
                    }
                }
            }
        } else {
            // A frame of another size fills the projector's image, as a scaler would show it
            // (nearest neighbour): light is never silently dropped.
            for (int y = 0; y < proj_.height; ++y) {
                float* o = projector_.ptr<float>(y);
                const uint8_t* src = img.ptr<uint8_t>(
                    std::min(img.rows - 1, static_cast<int>((y + 0.5) * img.rows / proj_.height)));
                for (int x = 0; x < proj_.width; ++x) {
                    const int sx = std::min(img.cols - 1,
                                            static_cast<int>((x + 0.5) * img.cols / proj_.width));
                    const float v =
                        colour ? wb * src[3 * sx] + wg * src[3 * sx + 1] + wr * src[3 * sx + 2]
                               : wsum * src[sx];
                    o[x] = any ? o[x] + v : v;
                }
            }
        }
        any = true;
    }
    uniformProjector_ = dark;
    if (!any)
        return false;
    // The black level on top, and in the same pass whether the image is one level everywhere.
    const auto d = static_cast<float>(dark);
    float lo = projector_.at<float>(0, 0), hi = lo;
    for (int y = 0; y < proj_.height; ++y) {
        float* o = projector_.ptr<float>(y);
        for (int x = 0; x < proj_.width; ++x) {
            lo = std::min(lo, o[x]);
            hi = std::max(hi, o[x]);
            o[x] += d;
        }
    }
    projectorFlat_ = hi - lo < 1e-6f;
    blur(projector_, projTmp_, defocus_);
    // The light scattered under the skin: a wide blur, done at half resolution (it has no fine
    // detail left to lose).
    for (int y = 0; y < scatter_.rows; ++y) {
        const float* r0 = projector_.ptr<float>(std::min(2 * y, proj_.height - 1));
        const float* r1 = projector_.ptr<float>(std::min(2 * y + 1, proj_.height - 1));
        float* o = scatter_.ptr<float>(y);
        for (int x = 0; x < scatter_.cols; ++x) {
            const int x0 = std::min(2 * x, proj_.width - 1);
            const int x1 = std::min(2 * x + 1, proj_.width - 1);
            o[x] = 0.25f * (r0[x0] + r0[x1] + r1[x0] + r1[x1]);
        }
    }
    blur(scatter_, scatterTmp_, scatterKernel_);
    return true;
}

void FrameComposer::addProjectorRow(const ViewMaps& maps, int y, float* r) const {
    const float* direct = projector_.ptr<float>(0);
    const float* scattered = scatter_.ptr<float>(0);
    const int dw = projector_.cols, sw = scatter_.cols; // both continuous
    constexpr float kFrac = 1.0f / 65535;
    const float* g = maps.projGain.ptr<float>(y);
    const float* sg = maps.projScatterGain.ptr<float>(y);
    const int* dt = maps.projTap.ptr<int>(y);
    const uint16_t* df = maps.projFrac.ptr<uint16_t>(y);
    const int* st = maps.scatterTap.ptr<int>(y);
    const uint16_t* sf = maps.scatterFrac.ptr<uint16_t>(y);
    for (int x = 0; x < cam_.width; ++x) {
        if (dt[x] < 0)
            continue;
        float add = 0;
        if (g[x] > 0) {
            const float* p = direct + dt[x];
            const float fx = kFrac * df[2 * x], fy = kFrac * df[2 * x + 1];
            const float top = p[0] + fx * (p[1] - p[0]);
            const float bottom = p[dw] + fx * (p[dw + 1] - p[dw]);
            add += g[x] * (top + fy * (bottom - top));
        }
        if (sg[x] > 0) {
            const float* p = scattered + st[x];
            const float fx = kFrac * sf[2 * x], fy = kFrac * sf[2 * x + 1];
            const float top = p[0] + fx * (p[1] - p[0]);
            const float bottom = p[sw] + fx * (p[sw + 1] - p[sw]);
            add += sg[x] * (top + fy * (bottom - top));
        }
        r[x] += add;
    }
}

void FrameComposer::blur(cv::Mat& image, cv::Mat& tmp, const Kernel& k) {
    withRadius<ImageOp>(k.radius, image, tmp, k.w.data());
}

void FrameComposer::sensorRow(const ViewMaps& maps, const SensorParams& s,
                              const ExposureRequest& request, int y, const float* r, uint8_t* o) {
    const auto scale = static_cast<float>(request.exposureS * request.gain * s.dnPerUnit);
    // sigma_DN^2 = DN * gain / e_per_DN + (read_e * gain / e_per_DN)^2
    const auto shot = static_cast<float>(request.gain / s.electronsPerDn);
    const auto read2 =
        static_cast<float>(std::pow(s.readNoiseE * request.gain / s.electronsPerDn, 2));
    const auto black = static_cast<float>(s.blackLevelDn);
    const float* off = maps.offset.ptr<float>(y);
    if (!request.noise) {
        for (int x = 0; x < cam_.width; ++x) {
            const float v = black + scale * r[x] + off[x];
            o[x] = static_cast<uint8_t>(std::clamp(v, 0.0f, 255.0f) + 0.5f);
        }
        return;
    }
    const float* table = normalTable().v;
    Xorshift rng{mix64(request.noiseSeed ^ mix64(static_cast<uint64_t>(y) + 1)) | 1};
    const float rowOffset =
        static_cast<float>(s.rowNoiseDn * request.gain) * table[rng.next() >> 52];
    // Standard normal samples for the row first (the serial part: the generator), then the
    // arithmetic in a loop the compiler vectorises.
    float* z = noise_.data();
    for (int x = 0; x < cam_.width; x += 5) {
        uint64_t bits = rng.next();
        for (int k = 0; k < 5; ++k, bits >>= 12)
            z[x + k] = table[bits & 4095]; // noise_ has 5 spare entries for the tail
    }
    const float base = black + rowOffset;
    for (int x = 0; x < cam_.width; ++x) {
        const float signal = std::max(0.0f, scale * r[x]);
        const float v = base + signal + std::sqrt(signal * shot + read2) * z[x] + off[x];
        // Round half up (v >= 0 after the clamp, so truncating v + 0.5 rounds).
        o[x] = static_cast<uint8_t>(std::clamp(v, 0.0f, 255.0f) + 0.5f);
    }
}

void FrameComposer::compose(const ViewMaps& maps, const SensorParams& sensor,
                            const ProjectorOptics& projector, const Illumination& light,
                            const ExposureRequest& request, cv::Mat& out) {
    out.create(cam_, CV_8UC1);
    lens_.set(sensor.lensBlurPx);
    defocus_.set(projector.defocusPx);
    scatterKernel_.set(0.5 * projector.skinScatterPx);
    const auto led = static_cast<float>(std::clamp(light.nirLedFraction, 0.0, 1.0));
    const auto amb = static_cast<float>(request.ambientScale);
    const bool lit = projectorLight(projector, light);
    if (request.warp) {
        for (int y = 0; y < cam_.height; ++y) {
            const float* n = maps.nir.ptr<float>(y);
            const float* a = maps.ambient.ptr<float>(y);
            float* t = rest_.ptr<float>(y);
            for (int x = 0; x < cam_.width; ++x)
                t[x] = led * n[x] + amb * a[x];
            if (lightMovesWithHand(lit))
                addProjectorLight(maps, y, lit, t);
        }
    }
    // Pass 1, per row: all the light, then the horizontal half of the lens blur.
    float* row = rowA_.data();
    const float* k = lens_.w.data();
    for (int y = 0; y < cam_.height; ++y) {
        lightRow(maps, y, led, amb, request, lit, row);
        withRadius<RowOp>(lens_.radius, row, tmp_.ptr<float>(y), cam_.width, k);
    }
    // Pass 2, per row: the vertical half, then the sensor.
    float* blurred = rowB_.data();
    for (int y = 0; y < cam_.height; ++y) {
        withRadius<ColumnOp>(lens_.radius, tmp_, y, k, blurred);
        sensorRow(maps, sensor, request, y, blurred, out.ptr<uint8_t>(y));
    }
}

} // namespace vl::sim
