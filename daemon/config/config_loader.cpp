// config_loader.cpp - walks the TOML document against the schema and collects every error.
#include "daemon/config/config_loader.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "daemon/config/config_schema.h"

namespace vl::config {

namespace {

std::string location(const std::string& path, const toml::source_region& src) {
    return path + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

// toml++ tables iterate in key order; errors are reported in file order.
struct LocatedError {
    toml::source_position at;
    std::string text;
};

void applyDocument(const toml::table& doc, const std::string& path, const Schema& schema,
                   std::vector<std::string>& out) {
    std::vector<LocatedError> errors;
    const auto report = [&](const toml::source_region& src, std::string text) {
        errors.push_back({src.begin, location(path, src) + ": " + std::move(text)});
    };
    for (const auto& [sectionKey, sectionNode] : doc) {
        const std::string sectionName(sectionKey.str());
        const SectionSchema* section = schema.find(sectionName);
        if (!sectionNode.is_table()) {
            report(sectionKey.source(),
                   sectionName + ": key outside any section (expected a [section] table)");
            continue;
        }
        if (!section) {
            std::string known;
            for (const auto& s : schema.sections())
                known += (known.empty() ? "" : ", ") + s->name();
            report(sectionKey.source(),
                   "[" + sectionName + "]: unknown section (known: " + known + ")");
            continue;
        }
        for (const auto& [key, value] : *sectionNode.as_table()) {
            const std::string keyName(key.str());
            const KeySchema* k = section->find(keyName);
            if (!k) {
                report(key.source(), sectionName + "." + keyName + ": unknown key in section [" +
                                         sectionName + "]");
                continue;
            }
            const std::string err = k->assign(value);
            if (!err.empty())
                report(value.source(), sectionName + "." + keyName + ": " + err);
        }
    }
    std::stable_sort(errors.begin(), errors.end(), [](const auto& a, const auto& b) {
        return a.at.line != b.at.line ? a.at.line < b.at.line : a.at.column < b.at.column;
    });
    for (auto& e : errors)
        out.push_back(std::move(e.text));
}

void applyOverride(const Override& o, const Schema& schema, std::vector<std::string>& errors) {
    const std::string where = "--set " + o.section + "." + o.key;
    const SectionSchema* section = schema.find(o.section);
    if (!section) {
        errors.push_back(where + ": unknown section [" + o.section + "]");
        return;
    }
    const KeySchema* k = section->find(o.key);
    if (!k) {
        errors.push_back(where + ": unknown key in section [" + o.section + "]");
        return;
    }
    // String keys take the text as it is (paths need no quotes); others parse as TOML values.
    std::string err;
    if (k->typeName == "string") {
        std::string v = o.value;
        if (v.size() >= 2 && v.front() == '"' && v.back() == '"')
            v = v.substr(1, v.size() - 2);
        err = k->assign(toml::value<std::string>(v));
    } else {
        try {
            const toml::table t = toml::parse("v = " + o.value, std::string_view("--set"));
            err = k->assign(*t.get("v"));
        } catch (const toml::parse_error&) {
            err = "\"" + o.value + "\" is not a valid " + k->typeName;
        }
    }
    if (!err.empty())
        errors.push_back(where + ": " + err);
}

} // namespace

Expected<Override> parseOverride(std::string_view text) {
    const size_t eq = text.find('=');
    const size_t dot = text.find('.');
    if (eq == std::string_view::npos || dot == std::string_view::npos || dot > eq || dot == 0 ||
        dot + 1 == eq)
        return Error::badInput("--set " + std::string(text) + ": expected section.key=value");
    return Override{std::string(text.substr(0, dot)),
                    std::string(text.substr(dot + 1, eq - dot - 1)),
                    std::string(text.substr(eq + 1))};
}

LoadReport loadConfigText(std::string_view text, const std::string& path,
                          const std::vector<Override>& overrides) {
    LoadReport report;
    const Schema schema = buildSchema(report.config);
    try {
        const toml::table doc = toml::parse(text, std::string_view(path));
        applyDocument(doc, path, schema, report.errors);
    } catch (const toml::parse_error& e) {
        report.errors.push_back(location(path, e.source()) +
                                ": TOML syntax: " + std::string(e.description()));
        return report;
    }
    for (const Override& o : overrides)
        applyOverride(o, schema, report.errors);
    return report;
}

LoadReport loadConfig(const std::string& path, const std::vector<Override>& overrides) {
    const auto refused = [&](const std::string& why) {
        LoadReport report;
        report.errors.push_back(path + ": " + why);
        return report;
    };
    // A directory opens as a stream that reads nothing: it would load as the built-in defaults.
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        return refused("is a directory, not a config file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return refused("cannot open config file");
    // Read in blocks up to a bound (a path to a device or a pipe need not have a size).
    constexpr size_t kMaxBytes = size_t{16} << 20U;
    std::string text;
    char block[65536];
    while (in.read(block, sizeof block) || in.gcount() > 0) {
        text.append(block, static_cast<size_t>(in.gcount()));
        if (text.size() > kMaxBytes)
            return refused("larger than 16 MiB, not a config file");
    }
    if (in.bad())
        return refused("read error");
    return loadConfigText(text, path, overrides);
}

std::string formatConfig(const Config& config) {
    Config copy = config;
    const Schema schema = buildSchema(copy);
    std::string out;
    for (const auto& s : schema.sections()) {
        out += "[" + s->name() + "]\n";
        for (const auto& k : s->keys())
            out += k->name + " = " + k->show() + "\n";
    }
    return out;
}

} // namespace vl::config
