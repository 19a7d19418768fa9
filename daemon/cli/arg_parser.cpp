// arg_parser.cpp
#include "daemon/cli/arg_parser.h"

#include <charconv>
#include <cstdlib>

namespace vl::cli {

std::optional<std::string> ParsedArgs::get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end() || it->second.empty())
        return std::nullopt;
    return it->second.back();
}

std::string ParsedArgs::get(const std::string& name, const std::string& fallback) const {
    return get(name).value_or(fallback);
}

const std::vector<std::string>& ParsedArgs::all(const std::string& name) const {
    static const std::vector<std::string> empty;
    auto it = values_.find(name);
    return it == values_.end() ? empty : it->second;
}

bool ParsedArgs::has(const std::string& name) const {
    return values_.count(name) != 0;
}

Expected<int> ParsedArgs::getInt(const std::string& name, int fallback, int lo, int hi) const {
    auto v = get(name);
    if (!v)
        return fallback;
    int out = 0;
    const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
    if (ec != std::errc() || ptr != v->data() + v->size())
        return Error::badInput("--" + name + ": \"" + *v + "\" is not an integer");
    if (out < lo || out > hi)
        return Error::badInput("--" + name + ": " + *v + " out of range " + std::to_string(lo) +
                               " .. " + std::to_string(hi));
    return out;
}

Expected<double> ParsedArgs::getDouble(const std::string& name, double fallback, double lo,
                                       double hi) const {
    auto v = get(name);
    if (!v)
        return fallback;
    char* end = nullptr;
    const double out = std::strtod(v->c_str(), &end);
    if (v->empty() || end != v->c_str() + v->size())
        return Error::badInput("--" + name + ": \"" + *v + "\" is not a number");
    if (!(out >= lo && out <= hi))
        return Error::badInput("--" + name + ": " + *v + " out of range");
    return out;
}

ArgParser::ArgParser(std::string usage, std::string description)
    : usage_(std::move(usage))
    , description_(std::move(description)) {}

ArgParser& ArgParser::option(std::string name, std::string help) {
    specs_.push_back({std::move(name), std::move(help), true, false});
    return *this;
}
ArgParser& ArgParser::repeated(std::string name, std::string help) {
    specs_.push_back({std::move(name), std::move(help), true, true});
    return *this;
}
ArgParser& ArgParser::flag(std::string name, std::string help) {
    specs_.push_back({std::move(name), std::move(help), false, false});
    return *this;
}
ArgParser& ArgParser::positional(std::string name, std::string help, bool required) {
    positionals_.push_back({std::move(name), std::move(help), required});
    return *this;
}

const ArgParser::Spec* ArgParser::find(const std::string& name) const {
    for (const Spec& s : specs_)
        if (s.name == name)
            return &s;
    return nullptr;
}

Expected<ParsedArgs> ArgParser::parse(int argc, char** argv) const {
    ParsedArgs out;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            out.help_ = true;
            return out;
        }
        if (arg.rfind("--", 0) == 0 && arg.size() > 2) {
            std::string name = arg.substr(2);
            std::optional<std::string> inlineValue;
            if (auto eq = name.find('='); eq != std::string::npos) {
                inlineValue = name.substr(eq + 1);
                name = name.substr(0, eq);
            }
            const Spec* spec = find(name);
            if (!spec)
                return Error::badInput("unknown option --" + name + " (see --help)");
            if (!spec->takesValue) {
                if (inlineValue)
                    return Error::badInput("option --" + name + " takes no value");
                out.values_[name].push_back("1");
                continue;
            }
            std::string value;
            if (inlineValue)
                value = *inlineValue;
            else if (i + 1 < argc)
                value = argv[++i];
            else
                return Error::badInput("option --" + name + " needs a value");
            auto& list = out.values_[name];
            if (!spec->repeatable && !list.empty())
                return Error::badInput("option --" + name + " given twice");
            list.push_back(value);
            continue;
        }
        out.positionals_.push_back(arg);
    }
    size_t required = 0;
    for (const auto& p : positionals_)
        required += p.required ? 1 : 0;
    if (out.positionals_.size() < required)
        return Error::badInput("missing " + positionals_[out.positionals_.size()].name +
                               " (usage: " + usage_ + ")");
    if (out.positionals_.size() > positionals_.size())
        return Error::badInput("unexpected argument \"" + out.positionals_[positionals_.size()] +
                               "\" (usage: " + usage_ + ")");
    return out;
}

std::string ArgParser::help() const {
    std::string h = "usage: " + usage_ + "\n\n" + description_ + "\n";
    if (!positionals_.empty() || !specs_.empty())
        h += "\n";
    for (const auto& p : positionals_)
        h += "  " + p.name + std::string(p.name.size() < 22 ? 22 - p.name.size() : 1, ' ') +
             p.help + "\n";
    for (const auto& s : specs_) {
        const std::string left = "--" + s.name + (s.takesValue ? " VALUE" : "");
        h +=
            "  " + left + std::string(left.size() < 22 ? 22 - left.size() : 1, ' ') + s.help + "\n";
    }
    return h;
}

} // namespace vl::cli
