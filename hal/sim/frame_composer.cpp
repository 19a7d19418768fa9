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

inline float bilinear(const cv::Mat& m, float x, float y) {
    const int w = m.cols, h = m.rows;
    x = std::clamp(x, 0.0f, static_cast<float>(w - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(h - 1));
    const int ix = std::min(static_cast<int>(x), w - 2), iy = std::min(static_cast<int>(y), h - 2);
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    const float* r0 = m.ptr<float>(iy) + ix;
    const float* r1 = m.ptr<float>(iy + 1) + ix;
    return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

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
    radiance_.create(cam_, CV_32F);
    tmp_.create(cam_, CV_32F);
    projector_.create(proj_, CV_32F);
    projTmp_.create(proj_, CV_32F);
    scatter_.create((proj_.height + 1) / 2, (proj_.width + 1) / 2, CV_32F);
    scatterTmp_.create(scatter_.size(), CV_32F);
    (void)normalTable(); // build the table now, not in the first frame
}

void FrameComposer::baseLight(const ViewMaps& maps, double ledFraction,
                              const ExposureRequest& request) {
    const auto led = static_cast<float>(ledFraction);
    const auto amb = static_cast<float>(request.ambientScale);
    if (!request.warp) {
        for (int y = 0; y < cam_.height; ++y) {
            const float* n = maps.nir.ptr<float>(y);
            const float* a = maps.ambient.ptr<float>(y);
            float* r = radiance_.ptr<float>(y);
            for (int x = 0; x < cam_.width; ++x)
                r[x] = led * n[x] + amb * a[x];
        }
        return;
    }
    const cv::Matx33d& H = *request.warp;
    for (int y = 0; y < cam_.height; ++y) {
        float* r = radiance_.ptr<float>(y);
        double X = H(0, 1) * y + H(0, 2), Y = H(1, 1) * y + H(1, 2), W = H(2, 1) * y + H(2, 2);
        for (int x = 0; x < cam_.width; ++x, X += H(0, 0), Y += H(1, 0), W += H(2, 0)) {
            const auto sx = static_cast<float>(X / W), sy = static_cast<float>(Y / W);
            r[x] = led * bilinear(maps.nir, sx, sy) + amb * bilinear(maps.ambient, sx, sy);
        }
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
        if (img.size() != proj_ || (img.type() != CV_8UC3 && img.type() != CV_8UC1))
            continue; // not what a projector frame is; the sim camera ignores it
        const float scale = static_cast<float>(e.fraction * (1 - p.blackLevel) / 255.0);
        const auto wb = static_cast<float>(p.bgrResponse[0] * scale);
        const auto wg = static_cast<float>(p.bgrResponse[1] * scale);
        const auto wr = static_cast<float>(p.bgrResponse[2] * scale);
        const float wsum = wb + wg + wr;
        for (int y = 0; y < proj_.height; ++y) {
            float* o = projector_.ptr<float>(y);
            if (img.type() == CV_8UC3) {
                const uint8_t* s = img.ptr<uint8_t>(y);
                for (int x = 0; x < proj_.width; ++x, s += 3) {
                    const float v = wb * s[0] + wg * s[1] + wr * s[2];
                    o[x] = any ? o[x] + v : v;
                }
            } else {
                const uint8_t* s = img.ptr<uint8_t>(y);
                for (int x = 0; x < proj_.width; ++x) {
                    const float v = wsum * s[x];
                    o[x] = any ? o[x] + v : v;
                }
            }
        }
        any = true;
    }
    uniformProjector_ = dark;
    if (!any)
        return false;
    const auto d = static_cast<float>(dark);
    for (int y = 0; y < proj_.height; ++y) {
        float* o = projector_.ptr<float>(y);
        for (int x = 0; x < proj_.width; ++x)
            o[x] += d;
    }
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

void FrameComposer::addProjector(const ViewMaps& maps) {
    for (int y = 0; y < cam_.height; ++y) {
        const float* g = maps.projGain.ptr<float>(y);
        const float* u = maps.projU.ptr<float>(y);
        const float* v = maps.projV.ptr<float>(y);
        const float* sg = maps.projScatterGain.ptr<float>(y);
        float* r = radiance_.ptr<float>(y);
        for (int x = 0; x < cam_.width; ++x) {
            if (g[x] > 0)
                r[x] += g[x] * bilinear(projector_, u[x], v[x]);
            if (sg[x] > 0)
                r[x] += sg[x] * bilinear(scatter_, 0.5f * (u[x] - 0.5f), 0.5f * (v[x] - 0.5f));
        }
    }
}

void FrameComposer::blur(cv::Mat& image, cv::Mat& tmp, const Kernel& k) {
    if (k.radius == 0)
        return;
    const int w = image.cols, h = image.rows, r = k.radius;
    for (int y = 0; y < h; ++y) {
        const float* s = image.ptr<float>(y);
        float* o = tmp.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            float acc = 0;
            if (x >= r && x + r < w) {
                for (int j = -r; j <= r; ++j)
                    acc += k.w[static_cast<size_t>(j + r)] * s[x + j];
            } else {
                for (int j = -r; j <= r; ++j)
                    acc += k.w[static_cast<size_t>(j + r)] * s[std::clamp(x + j, 0, w - 1)];
            }
            o[x] = acc;
        }
    }
    for (int y = 0; y < h; ++y) {
        float* o = image.ptr<float>(y);
        const float* rows[17];
        for (int j = -r; j <= r; ++j)
            rows[j + r] = tmp.ptr<float>(std::clamp(y + j, 0, h - 1));
        for (int x = 0; x < w; ++x) {
            float acc = 0;
            for (int j = 0; j <= 2 * r; ++j)
                acc += k.w[static_cast<size_t>(j)] * rows[j][x];
            o[x] = acc;
        }
    }
}

void FrameComposer::toSensor(const ViewMaps& maps, const SensorParams& s,
                             const ExposureRequest& request, cv::Mat& out) {
    const auto scale = static_cast<float>(request.exposureS * request.gain * s.dnPerUnit);
    // sigma_DN^2 = DN * gain / e_per_DN + (read_e * gain / e_per_DN)^2
    const auto shot = static_cast<float>(request.gain / s.electronsPerDn);
    const auto read2 =
        static_cast<float>(std::pow(s.readNoiseE * request.gain / s.electronsPerDn, 2));
    const auto black = static_cast<float>(s.blackLevelDn);
    const float* table = normalTable().v;
    for (int y = 0; y < cam_.height; ++y) {
        const float* r = radiance_.ptr<float>(y);
        const float* off = maps.offset.ptr<float>(y);
        uint8_t* o = out.ptr<uint8_t>(y);
        Xorshift rng{mix64(request.noiseSeed ^ mix64(static_cast<uint64_t>(y) + 1)) | 1};
        if (!request.noise) {
            for (int x = 0; x < cam_.width; ++x) {
                const float v = black + scale * r[x] + off[x];
                o[x] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
            }
            continue;
        }
        const float rowOffset =
            static_cast<float>(s.rowNoiseDn * request.gain) * table[rng.next() >> 52];
        uint64_t bits = 0;
        int left = 0;
        for (int x = 0; x < cam_.width; ++x) {
            if (left == 0) {
                bits = rng.next();
                left = 5;
            }
            const float z = table[bits & 4095];
            bits >>= 12;
            --left;
            const float signal = std::max(0.0f, scale * r[x]);
            const float v =
                black + signal + std::sqrt(signal * shot + read2) * z + off[x] + rowOffset;
            o[x] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
        }
    }
}

void FrameComposer::compose(const ViewMaps& maps, const SensorParams& sensor,
                            const ProjectorOptics& projector, const Illumination& light,
                            const ExposureRequest& request, cv::Mat& out) {
    out.create(cam_, CV_8UC1);
    lens_.set(sensor.lensBlurPx);
    defocus_.set(projector.defocusPx);
    scatterKernel_.set(0.5 * projector.skinScatterPx);
    baseLight(maps, std::clamp(light.nirLedFraction, 0.0, 1.0), request);
    if (projectorLight(projector, light)) {
        addProjector(maps);
    } else if (uniformProjector_ > 0) {
        const auto d = static_cast<float>(uniformProjector_);
        for (int y = 0; y < cam_.height; ++y) {
            const float* g = maps.projGain.ptr<float>(y);
            const float* sg = maps.projScatterGain.ptr<float>(y);
            float* r = radiance_.ptr<float>(y);
            for (int x = 0; x < cam_.width; ++x)
                r[x] += d * (g[x] + sg[x]);
        }
    }
    blur(radiance_, tmp_, lens_);
    toSensor(maps, sensor, request, out);
}

} // namespace vl::sim
