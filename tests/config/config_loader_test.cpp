// The strict config: errors with file:line:column and the key; overrides; shipped files valid
// and fully documented.
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.h"
#include "daemon/config/config_schema.h"
#include "daemon/service/runtime.h"
#include "tests/support/test_support.h"

namespace vl::config {
namespace {

TEST(ConfigLoader, UnknownSectionReportsLineAndColumn) {
    const auto r = loadConfigText("[display]\nbackend = \"png\"\n\n[bogus]\nx = 1\n", "t.toml");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].find("t.toml:4:"), std::string::npos) << r.errors[0];
    EXPECT_NE(r.errors[0].find("bogus"), std::string::npos) << r.errors[0];
}

TEST(ConfigLoader, UnknownKeyWrongTypeAndRangeAreAllReported) {
    const auto r = loadConfigText("[display]\n"
                                  "backend = \"pngg\"\n"
                                  "max_overlay_age_ms = 1\n"
                                  "colour = 3\n"
                                  "[log]\n"
                                  "level = 5\n",
                                  "t.toml");
    ASSERT_EQ(r.errors.size(), 4u);
    EXPECT_NE(r.errors[0].find("t.toml:2:11: display.backend"), std::string::npos) << r.errors[0];
    EXPECT_NE(r.errors[1].find("t.toml:3:22: display.max_overlay_age_ms"), std::string::npos)
        << r.errors[1];
    EXPECT_NE(r.errors[1].find("out of range"), std::string::npos);
    EXPECT_NE(r.errors[2].find("t.toml:4:1: display.colour: unknown key"), std::string::npos)
        << r.errors[2];
    EXPECT_NE(r.errors[3].find("t.toml:6:9: log.level: expected string"), std::string::npos)
        << r.errors[3];
}

TEST(ConfigLoader, SyntaxErrorHasLocation) {
    const auto r = loadConfigText("[display]\nbackend = \n", "t.toml");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].find("t.toml:2:"), std::string::npos) << r.errors[0];
}

TEST(ConfigLoader, OverridesAreValidatedLikeTheFile) {
    auto o1 = parseOverride("display.dir=/tmp/x");
    auto o2 = parseOverride("display.max_overlay_age_ms=300");
    ASSERT_TRUE(o1.ok() && o2.ok());
    auto r = loadConfigText("[display]\nbackend = \"png\"\n", "t.toml", {*o1, *o2});
    ASSERT_TRUE(r.ok()) << r.errors[0];
    EXPECT_EQ(r.config.display.dir, "/tmp/x");
    EXPECT_EQ(r.config.display.maxOverlayAgeMs, 300);

    auto bad = parseOverride("display.max_overlay_age_ms=abc");
    ASSERT_TRUE(bad.ok());
    r = loadConfigText("", "t.toml", {*bad});
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].find("--set display.max_overlay_age_ms"), std::string::npos);
    EXPECT_FALSE(parseOverride("nodot=1").ok());
    EXPECT_FALSE(parseOverride("display.dir").ok());
}

// [stereo]: the 3D parameters reach stereo::StereoParams; the prior is one of its names.
TEST(ConfigLoader, StereoSectionSetsTheReconstructionAndRefusesAnUnknownPrior) {
    auto r = loadConfigText("[stereo]\n"
                            "prior = \"skinsurface\"\n"
                            "max_depth_mm = 6\n"
                            "min_vein_depth_mm = 0.7\n"
                            "track_max_frames = 10\n",
                            "t.toml");
    ASSERT_TRUE(r.ok()) << r.errors[0];
    EXPECT_EQ(r.config.stereo.prior.source, stereo::PriorSource::SkinSurface);
    EXPECT_DOUBLE_EQ(r.config.stereo.match.maxDepthMm, 6.0);
    EXPECT_DOUBLE_EQ(r.config.stereo.fit.minVeinDepthMm, 0.7);
    EXPECT_EQ(r.config.stereo.track.maxTrackedFrames, 10);
    EXPECT_NE(formatConfig(r.config).find("prior = \"skinsurface\""), std::string::npos);

    r = loadConfigText("[stereo]\nprior = \"surf\"\nmax_depth_mm = 99\nprior2 = 1\n", "t.toml");
    ASSERT_EQ(r.errors.size(), 3u);
    EXPECT_NE(r.errors[0].find("t.toml:2:9: stereo.prior: value \"surf\" is not one of "
                               "\"plane\" | \"skinplane\" | \"skinsurface\""),
              std::string::npos)
        << r.errors[0];
    EXPECT_NE(r.errors[1].find("stereo.max_depth_mm"), std::string::npos) << r.errors[1];
    EXPECT_NE(r.errors[2].find("stereo.prior2: unknown key"), std::string::npos) << r.errors[2];
    // The defaults are the code's, and the shipped file writes them out.
    EXPECT_EQ(loadConfigText("", "t.toml").config.stereo, stereo::StereoParams{});
    const auto shipped = loadConfig((test::sourceDir() / "config" / "veinlight.toml").string());
    ASSERT_TRUE(shipped.ok());
    EXPECT_EQ(shipped.config.stereo, stereo::StereoParams{});
}

TEST(ConfigLoader, IntegerIsAcceptedForFloatKeys) {
    const auto r = loadConfigText("[pipeline]\nbudget_ms = 20\n", "t.toml");
    ASSERT_TRUE(r.ok());
    EXPECT_DOUBLE_EQ(r.config.pipeline.budgetMs, 20.0);
}

// A path that is not a config file must not load as the built-in defaults.
TEST(ConfigLoader, ADirectoryOrAnEndlessDeviceIsNoConfigFile) {
    const auto dir = test::scratchDir("config_not_a_file");
    auto r = loadConfig(dir.string());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0], dir.string() + ": is a directory, not a config file");
    r = loadConfig("/dev/zero");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0], "/dev/zero: larger than 16 MiB, not a config file");
    r = loadConfig((dir / "absent.toml").string());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_NE(r.errors[0].find("absent.toml: cannot open config file"), std::string::npos);
    // An empty file is the defaults, on purpose.
    std::ofstream(dir / "empty.toml") << "";
    EXPECT_TRUE(loadConfig((dir / "empty.toml").string()).ok());
}

TEST(ShippedConfigs, AreValid) {
    for (const char* name : {"veinlight.toml", "demo.toml", "drive.toml"}) {
        const auto r = loadConfig((test::sourceDir() / "config" / name).string());
        EXPECT_TRUE(r.ok()) << name << ": " << (r.errors.empty() ? "" : r.errors[0]);
    }
}

// Every key of the schema is written out, with a comment above it, in config/veinlight.toml,
// and the file sets nothing the schema does not know (checked by AreValid).
TEST(ShippedConfigs, DefaultConfigDocumentsEveryKey) {
    std::ifstream in(test::sourceDir() / "config" / "veinlight.toml");
    ASSERT_TRUE(in);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    std::set<std::string> documented;
    std::string section;
    const std::regex sectionRe(R"(^\[([a-z_]+)\]\s*$)");
    const std::regex keyRe(R"(^([a-z_0-9]+)\s*=)");
    for (size_t i = 0; i < lines.size(); ++i) {
        std::smatch m;
        if (std::regex_search(lines[i], m, sectionRe))
            section = m[1];
        else if (std::regex_search(lines[i], m, keyRe) && i > 0 && lines[i - 1].rfind("#", 0) == 0)
            documented.insert(section + "." + std::string(m[1]));
    }
    Config c;
    const Schema schema = buildSchema(c);
    for (const auto& s : schema.sections())
        for (const auto& k : s->keys())
            EXPECT_TRUE(documented.count(s->name() + "." + k->name))
                << s->name() << "." << k->name << " is not documented in config/veinlight.toml";
}

// A reload that changes only hot keys, or the classifier (which the daemon does not use), keeps
// the running devices; any other change rebuilds them.
TEST(ConfigReload, ClassifierAndHotKeysKeepTheRuntimeOtherKeysRebuildIt) {
    const Config base;
    Config next = base;
    next.classifier.model = "drive_classifier.yml";
    next.log.level = "debug";
    EXPECT_TRUE(service::Runtime::isHotChange(base, next));
    next.segmentation.downsample = base.segmentation.downsample + 1;
    EXPECT_FALSE(service::Runtime::isHotChange(base, next));
}

} // namespace
} // namespace vl::config
