// scan_shading.cpp
#include "tests/segmentation/scan_shading.h"

#include "hal/io/capture_dir.h"
#include "pipeline/structured_light/skin_scanner.h"
#include "pipeline/structured_light/skin_shading.h"

namespace vl::segmentation::eval {

Expected<std::array<cv::Mat1f, 2>> shadingFromScan(const std::filesystem::path& dir) {
    namespace sl = vl::structured_light;
    auto capture = io::openCapture(dir);
    if (!capture)
        return capture.error();
    if (!capture->gray)
        return Error::badInput(dir.string() + ": no gray/ set to scan the skin from");
    auto rig = capture->calib.rig((dir / "calib.yaml").string());
    if (!rig)
        return rig.error();
    auto left = io::loadGray(*capture, io::View::Left);
    if (!left)
        return left.error();
    auto right = io::loadGray(*capture, io::View::Right);
    if (!right)
        return right.error();
    sl::SkinScanner scanner(*rig, *capture->gray, {});
    auto skin = scanner.scan(*left, *right);
    if (!skin)
        return skin.error().in(dir.string() + ": skin scan");
    std::array<cv::Mat1f, 2> maps;
    for (int view = 0; view < 2; ++view) {
        auto map = sl::skinShading(**skin, *rig, view);
        if (!map)
            return map.error().in(dir.string());
        maps[static_cast<size_t>(view)] = std::move(*map);
    }
    return maps;
}

} // namespace vl::segmentation::eval
