// classifier_file.cpp - see classifier_file.h.
#include "hal/io/classifier_file.h"

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "hal/io/atomic_file.h"
#include "hal/io/yaml_file.h"

namespace vl::io {
namespace {

using segmentation::MlpLayer;
using segmentation::VesselClassifierModel;

Expected<Eigen::MatrixXf> matrixNode(const cv::FileNode& node, const std::string& where) {
    cv::Mat m;
    try {
        if (node.isMap())
            node >> m;
    } catch (const cv::Exception& e) {
        return Error::badInput(where + " is not a matrix: " + e.err);
    }
    if (m.empty() || m.channels() != 1)
        return Error::badInput(where + " is not a matrix");
    cv::Mat f;
    m.convertTo(f, CV_32F);
    Eigen::MatrixXf out;
    cv::cv2eigen(f, out);
    if (!out.allFinite())
        return Error::badInput(where + " holds a non-finite value");
    return out;
}

Expected<VesselClassifierModel> parse(cv::FileStorage& fs, const std::string& file) {
    VesselClassifierModel model;
    std::string format;
    fs["format"] >> format;
    if (format != kClassifierFormat)
        return Error::badInput(file + ": node 'format' is \"" + format + "\", expected \"" +
                               kClassifierFormat + "\"");
    fs["trained_on"] >> model.trainedOn;
    const cv::FileNode threshold = fs["threshold"];
    if (!threshold.isReal() && !threshold.isInt())
        return Error::badInput(file + ": node 'threshold' is missing or not a number");
    model.threshold = static_cast<float>(static_cast<double>(threshold));
    const cv::FileNode features = fs["features"];
    if (!features.isSeq() || features.empty())
        return Error::badInput(file + ": node 'features' must be a list of feature names");
    for (const auto& f : features) {
        if (!f.isString())
            return Error::badInput(file + ": node 'features' holds a value that is not a name");
        model.featureNames.push_back(static_cast<std::string>(f));
    }
    const cv::FileNode layers = fs["layers"];
    if (!layers.isSeq() || layers.empty())
        return Error::badInput(file + ": node 'layers' must be a list of layers");
    std::vector<MlpLayer> net;
    int index = 0;
    for (const auto& l : layers) {
        const std::string where = file + ": layer " + std::to_string(++index);
        auto w = matrixNode(l["weights"], where + " 'weights'");
        if (!w)
            return w.error();
        auto b = matrixNode(l["bias"], where + " 'bias'");
        if (!b)
            return b.error();
        if (b->cols() != 1)
            return Error::badInput(where + " 'bias' must be one column");
        net.push_back({std::move(*w), b->col(0)});
    }
    auto mlp = segmentation::Mlp::fromLayers(std::move(net));
    if (!mlp)
        return mlp.error().in(file);
    model.net = std::move(*mlp);
    return model;
}

} // namespace

Expected<VesselClassifierModel> readClassifierModel(const std::filesystem::path& path) {
    const std::string file = path.string();
    try {
        cv::FileStorage fs;
        if (auto s = openYamlMapping(path, fs); !s)
            return s.error();
        return parse(fs, file);
    } catch (const cv::Exception& e) {
        return Error::badInput(file + ": malformed YAML: " + e.err);
    }
}

std::string formatClassifierModel(const VesselClassifierModel& model) {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                    cv::FileStorage::FORMAT_YAML);
    fs << "format" << kClassifierFormat;
    fs << "trained_on" << model.trainedOn;
    // The threshold as the decimal it was chosen as (0.475), not its float's expansion.
    fs << "threshold" << std::round(static_cast<double>(model.threshold) * 1e4) / 1e4;
    fs << "features"
       << "[";
    for (const auto& n : model.featureNames)
        fs << n;
    fs << "]";
    fs << "layers"
       << "[";
    for (const auto& l : model.net.layers()) {
        cv::Mat w, b;
        cv::eigen2cv(l.weights, w);
        cv::eigen2cv(Eigen::MatrixXf(l.bias), b);
        fs << "{"
           << "weights" << w << "bias" << b << "}";
    }
    fs << "]";
    return fs.releaseAndGetString();
}

Status writeClassifierModel(const std::filesystem::path& path, const VesselClassifierModel& model) {
    return writeFileAtomically(path, formatClassifierModel(model));
}

} // namespace vl::io
