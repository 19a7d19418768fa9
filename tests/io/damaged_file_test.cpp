// Every kind of file the device reads, damaged: cut short at many points and with single bytes
// overwritten. Whatever the damage, a reader answers with a result or with an error that names
// the file - never a crash, an exception or a hang (CI runs this suite under ASan and UBSan
// too) - and a file cut short never reads as something the whole file does not say: a calib.yaml
// cut inside a number must not give a rig with that number shortened.
//
// What "says" means per format: the reader's result written out again by the format's own
// writer, one line per fact. A result read from a cut file may say less than the whole file (a
// calib.yaml without its projector nodes is a valid file) but nothing else. And a text file
// saved by a Windows editor (CRLF line ends, a UTF-8 byte order mark) reads the same.
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "daemon/config/config_loader.h"
#include "hal/io/calib_file.h"
#include "hal/io/calibration_capture.h"
#include "hal/io/capture_dir.h"
#include "hal/io/classifier_file.h"
#include "hal/io/ply_file.h"
#include "hal/io/veins_json.h"
#include "pipeline/segmentation/pixel_features.h"
#include "tests/support/process.h"
#include "tests/support/test_support.h"

namespace vl::io {
namespace {

namespace fs = std::filesystem;

// What a reader made of a file: the lines its format's writer gives for the result.
using Facts = std::vector<std::string>;

Facts linesOf(const std::string& text) {
    Facts out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        out.push_back(line);
    return out;
}

struct FileFormat {
    std::string name;     // the test's parameter name
    std::string fileName; // as the device names it
    std::string bytes;    // a whole, valid file
    std::function<Expected<Facts>(const fs::path&)> read;
    // Plain `key: value` text has no end marker: a config or board.yaml cut inside its last
    // number reads as a shorter number, and a config's missing keys take their defaults - nothing
    // a reader can tell (requiring a final line break would refuse hand-written files). Their cut
    // files are checked for crashes and for errors naming the file only. The device writes both
    // atomically, so it never leaves one cut.
    bool cutMayChangeValues = false;
    bool text = true; // false for a binary format (a PNG, a binary PLY)
};

// gtest would print the parameter as its bytes.
void PrintTo(const FileFormat& format, std::ostream* os) {
    *os << format.name;
}

template <typename T, typename Format>
Expected<Facts> factsOf(Expected<T> read, Format&& format) {
    if (!read)
        return read.error();
    return linesOf(format(*read));
}

geometry::Rig sampleRig() {
    geometry::Rig rig;
    rig.left.K = {2324.67, 0, 641.91, 0, 2326.46, 496.66, 0, 0, 1};
    rig.left.dist = {-0.147, 0.161, 1.7e-4, -1.9e-4, 1.3e-3};
    rig.left.size = {1280, 1024};
    rig.right = rig.left;
    rig.right.K(0, 2) = 642.23;
    rig.leftToRight = {cv::Matx33d::eye(), {-98.25, 0.52, 14.125}};
    geometry::CameraModel proj;
    proj.K = {1500.5, 0, 640.25, 0, 1501.75, 700.5, 0, 0, 1};
    proj.dist = {0.021, -0.013, 0, 0};
    proj.size = {1280, 720};
    rig.projector = proj;
    rig.leftToProjector = geometry::RigidTransform{cv::Matx33d::eye(), {-50.5, -30.25, 5.75}};
    return rig;
}

stereo::VeinSet sampleVeins() {
    stereo::VeinSet veins;
    veins.hasDepth = true;
    for (int v = 0; v < 2; ++v) {
        stereo::VeinCurve curve;
        curve.first = static_cast<uint32_t>(veins.samples.size());
        curve.count = 6;
        curve.leftBranch = v;
        curve.rightBranch = v;
        curve.lengthMm = 5.f;
        for (int k = 0; k < 6; ++k) {
            stereo::VeinSample s;
            s.position = {10.25f * static_cast<float>(v) + static_cast<float>(k), 3.5f, 412.75f};
            s.tangent = {1, 0, 0};
            s.radiusMm = 1.125f;
            s.depthMm = 2.375f;
            veins.samples.push_back(s);
        }
        veins.veins.push_back(curve);
    }
    return veins;
}

segmentation::VesselClassifierModel sampleModel() {
    const auto k = static_cast<Eigen::Index>(segmentation::PixelFeatures::names().size());
    Eigen::MatrixXf w1(3, k);
    for (Eigen::Index i = 0; i < w1.size(); ++i)
        w1.data()[i] = 0.125f * static_cast<float>(i % 7) - 0.375f;
    std::vector<segmentation::MlpLayer> layers{
        {w1, Eigen::VectorXf::Constant(3, 0.25f)},
        {Eigen::MatrixXf::Constant(1, 3, -0.5f), Eigen::VectorXf::Constant(1, 0.75f)}};
    return {segmentation::PixelFeatures::names(), *segmentation::Mlp::fromLayers(std::move(layers)),
            0.45f, "the damaged-file test"};
}

std::vector<FileFormat> formats() {
    std::vector<FileFormat> out;
    out.push_back({"calib", "calib.yaml", formatCalibYaml(sampleRig()), [](const fs::path& p) {
                       return factsOf(readCalibFile(p),
                                      [](const CalibFile& c) { return formatCalibYaml(c); });
                   }});
    out.push_back({"patterns", "patterns.yaml",
                   formatPatternsYaml(structured_light::GrayCodeLayout({1280, 720}, 4)),
                   [](const fs::path& p) {
                       return factsOf(readPatternsFile(p), [](const auto& layout) {
                           return formatPatternsYaml(layout);
                       });
                   }});
    out.push_back({"board", "board.yaml", formatBoardYaml(calibration::Chessboard{9, 6, 20.25}),
                   [](const fs::path& p) {
                       return factsOf(readBoardFile(p),
                                      [](const auto& board) { return formatBoardYaml(board); });
                   },
                   /*cutMayChangeValues=*/true});
    const std::vector<cv::Point3f> cloud{
        {1.5f, -2.25f, 400.125f}, {3.75f, 0.5f, 401.5f}, {-8.0f, 12.5f, 399.75f}};
    const auto plyFacts = [](const fs::path& p) {
        return factsOf(readPly(p), [](const std::vector<cv::Point3f>& points) {
            std::ostringstream s;
            s.precision(9);
            for (const auto& q : points)
                s << q.x << ' ' << q.y << ' ' << q.z << '\n';
            return s.str();
        });
    };
    out.push_back({"ply_binary", "skin.ply", formatPly(cloud), plyFacts});
    out.back().text = false;
    out.push_back({"ply_ascii", "skin.ply", formatPly(cloud, PlyFormat::Ascii), plyFacts});
    out.push_back({"veins_json", "veins.json", formatVeinsJson(sampleVeins(), {4.5, 1.25, 2.5}),
                   [](const fs::path& p) {
                       return factsOf(readVeinsJson(p), [](const VeinsJsonFile& f) {
                           return formatVeinsJson(f.veins, f.timing);
                       });
                   }});
    out.push_back(
        {"classifier", "model.yml", formatClassifierModel(sampleModel()), [](const fs::path& p) {
             return factsOf(readClassifierModel(p),
                            [](const auto& model) { return formatClassifierModel(model); });
         }});
    {
        const std::string text = test::readFile(test::sourceDir() / "config" / "veinlight.toml");
        out.push_back({"config", "veinlight.toml", text,
                       [](const fs::path& p) -> Expected<Facts> {
                           auto report = config::loadConfig(p.string());
                           if (!report.ok())
                               return Error::badInput(report.errors.front());
                           return linesOf(config::formatConfig(report.config));
                       },
                       /*cutMayChangeValues=*/true});
    }
    {
        cv::Mat1b image(48, 64);
        for (int y = 0; y < image.rows; ++y)
            for (int x = 0; x < image.cols; ++x)
                image(y, x) = static_cast<uint8_t>((x * 7 + y * 13) % 251);
        std::vector<uint8_t> png;
        cv::imencode(".png", image, png);
        out.push_back(
            {"png", "nir_0000.png", std::string(png.begin(), png.end()), [](const fs::path& p) {
                 return factsOf(readImage(p), [](const cv::Mat& m) {
                     std::ostringstream s;
                     s << m.cols << 'x' << m.rows << " type " << m.type() << '\n';
                     for (int y = 0; y < m.rows; ++y) {
                         for (int x = 0; x < m.cols; ++x)
                             s << int(m.at<uint8_t>(y, x)) << ' ';
                         s << '\n';
                     }
                     return s.str();
                 });
             }});
        out.back().text = false;
    }
    return out;
}

class DamagedFile : public ::testing::TestWithParam<FileFormat> {
protected:
    void SetUp() override {
        dir_ = test::scratchDir("damaged_" + GetParam().name);
        path_ = dir_ / GetParam().fileName;
    }

    // Writes `bytes` as the file and reads it: the facts, or the error (which must name the
    // file). A reader that throws fails the test.
    Expected<Facts> readBytes(const std::string& bytes, const std::string& damage) {
        {
            std::ofstream out(path_, std::ios::binary | std::ios::trunc);
            out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        }
        try {
            auto r = GetParam().read(path_);
            if (!r) {
                EXPECT_NE(r.error().message.find(GetParam().fileName), std::string::npos)
                    << damage << ": the error does not name the file: " << r.error().message;
            }
            return r;
        } catch (const std::exception& e) {
            ADD_FAILURE() << damage << ": the reader threw: " << e.what();
        } catch (...) {
            ADD_FAILURE() << damage << ": the reader threw something";
        }
        return Error::failed("the reader threw");
    }

    fs::path dir_, path_;
};

TEST_P(DamagedFile, TheWholeFileReads) {
    auto whole = readBytes(GetParam().bytes, "the whole file");
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    EXPECT_FALSE(whole->empty());
}

// The text formats among them.
class DamagedTextFile : public DamagedFile {};

// A text file saved by an editor on Windows: CRLF line ends, perhaps a UTF-8 byte order mark.
// It reads as the same.
TEST_P(DamagedTextFile, AWindowsEditorsLineEndsAndByteOrderMarkReadTheSame) {
    auto whole = readBytes(GetParam().bytes, "the whole file");
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    std::string crlf;
    for (const char c : GetParam().bytes) {
        if (c == '\n')
            crlf += '\r';
        crlf += c;
    }
    for (const auto& [what, bytes] : {std::pair<std::string, std::string>{"CRLF line ends", crlf},
                                      {"a byte order mark", "\xEF\xBB\xBF" + GetParam().bytes},
                                      {"both", "\xEF\xBB\xBF" + crlf}}) {
        auto r = readBytes(bytes, what);
        if (r)
            EXPECT_EQ(*r, *whole) << what;
        else
            ADD_FAILURE() << what << " is refused: " << r.error().message;
    }
}

TEST_P(DamagedFile, AFileCutShortIsRefusedOrSaysOnlyWhatTheWholeOneSays) {
    const std::string& bytes = GetParam().bytes;
    auto whole = readBytes(bytes, "the whole file");
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    const std::multiset<std::string> said(whole->begin(), whole->end());
    // Every cut for a small file, 200 spread over a large one, and the last bytes always.
    std::set<size_t> cuts;
    const size_t n = bytes.size();
    for (size_t k = 0; k < 200; ++k)
        cuts.insert(k * n / 200);
    for (size_t k = 1; k <= std::min<size_t>(n, 8); ++k)
        cuts.insert(n - k);
    int refused = 0;
    for (const size_t cut : cuts) {
        const std::string damage =
            "cut at byte " + std::to_string(cut) + " of " + std::to_string(n);
        auto r = readBytes(bytes.substr(0, cut), damage);
        if (!r) {
            ++refused;
            continue;
        }
        if (GetParam().cutMayChangeValues)
            continue;
        // What a whole file says only once may be said only once.
        std::multiset<std::string> remaining = said;
        for (const std::string& fact : *r) {
            const auto it = remaining.find(fact);
            if (it == remaining.end()) {
                ADD_FAILURE() << damage << ": read as \"" << fact
                              << "\", which the whole file does not say";
                break;
            }
            remaining.erase(it);
        }
    }
    EXPECT_GT(refused, 0) << "no cut at all was refused";
}

TEST_P(DamagedFile, AnOverwrittenByteIsReadOrRefusedNamingTheFile) {
    const std::string& bytes = GetParam().bytes;
    const char values[] = {'\0', '\xff', 'x', '-', '9', '"', '{', '\n', ' ', '.', '[', ':', '#'};
    uint32_t state = 12345;
    for (int k = 0; k < 300; ++k) {
        state = state * 1664525u + 1013904223u; // a fixed sequence: the same bytes every run
        const size_t at = state % bytes.size();
        std::string damaged = bytes;
        damaged[at] = values[static_cast<size_t>(k) % std::size(values)];
        (void)readBytes(damaged, "byte " + std::to_string(at) + " overwritten with " +
                                     std::to_string(static_cast<int>(damaged[at])));
    }
}

TEST_P(DamagedFile, AFileOfAnotherShapeIsRefusedNamingTheFile) {
    const std::string others[] = {
        "",
        "\n",
        "%YAML:1.0\n",
        "%YAML:1.0\n---\n",
        "%YAML:1.0\n---\n- 1\n- 2\n",
        "%YAML:1.0\n---\nplain text\n",
        "[1, 2, 3]\n",
        "{}\n",
        "\"a string\"\n",
        "ply\nformat ascii 1.0\nelement vertex 2\nend_header\n",
        std::string("\x89PNG\r\n\x1a\n", 8),
        std::string(64, '\0'),
    };
    for (const std::string& other : others) {
        const std::string damage = "a file holding \"" + other.substr(0, 24) + "\"";
        auto r = readBytes(other, damage);
        // An empty config is a valid one: every key has its default.
        const bool blank = other.find_first_not_of('\n') == std::string::npos;
        if (GetParam().name == "config" && blank)
            EXPECT_TRUE(r.ok()) << damage << ": " << r.error().message;
        else
            EXPECT_FALSE(r.ok()) << damage << " was read";
    }
}

std::vector<FileFormat> textFormats() {
    std::vector<FileFormat> out;
    for (FileFormat& f : formats())
        if (f.text)
            out.push_back(std::move(f));
    return out;
}

std::string formatName(const ::testing::TestParamInfo<FileFormat>& param) {
    return param.param.name;
}

INSTANTIATE_TEST_SUITE_P(EveryTextFileTheDeviceReads, DamagedTextFile,
                         ::testing::ValuesIn(textFormats()), formatName);
INSTANTIATE_TEST_SUITE_P(EveryFileTheDeviceReads, DamagedFile, ::testing::ValuesIn(formats()),
                         formatName);

} // namespace
} // namespace vl::io
