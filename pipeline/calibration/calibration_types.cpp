// calibration_types.cpp
#include "pipeline/calibration/calibration_types.h"

#include <opencv2/calib3d.hpp>

namespace vl::calibration {

const char* modelName(DistortionModel model) {
    return model == DistortionModel::Rational ? "rational" : "standard";
}

std::optional<DistortionModel> parseModel(std::string_view name) {
    if (name == "standard")
        return DistortionModel::Standard;
    if (name == "rational")
        return DistortionModel::Rational;
    return std::nullopt;
}

int modelFlags(DistortionModel model) {
    return model == DistortionModel::Rational ? cv::CALIB_RATIONAL_MODEL : 0;
}

} // namespace vl::calibration
