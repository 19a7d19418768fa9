// arg_parser.h - the small, strict command-line parser every subcommand uses.
//
// Options are "--name VALUE" or "--name=VALUE", flags are "--name"; anything unknown is an
// error (exit status 2) that names the option. "--help" is always understood.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/base/expected.h"

namespace vl::cli {

class ParsedArgs {
public:
    [[nodiscard]] std::optional<std::string> get(const std::string& name) const;
    [[nodiscard]] std::string get(const std::string& name, const std::string& fallback) const;
    [[nodiscard]] const std::vector<std::string>& all(const std::string& name) const;
    [[nodiscard]] bool has(const std::string& name) const;
    [[nodiscard]] const std::vector<std::string>& positionals() const { return positionals_; }
    [[nodiscard]] bool helpRequested() const { return help_; }

    // Typed accessors: an unparsable or out-of-range value is a bad-input error naming it.
    [[nodiscard]] Expected<int> getInt(const std::string& name, int fallback, int lo, int hi) const;
    [[nodiscard]] Expected<double> getDouble(const std::string& name, double fallback, double lo,
                                             double hi) const;

private:
    friend class ArgParser;
    std::map<std::string, std::vector<std::string>> values_;
    std::vector<std::string> positionals_;
    bool help_ = false;
};

class ArgParser {
public:
    ArgParser(std::string usage, std::string description);
    ArgParser& option(std::string name, std::string help);   // takes a value
    ArgParser& repeated(std::string name, std::string help); // takes a value, may repeat
    ArgParser& flag(std::string name, std::string help);
    ArgParser& positional(std::string name, std::string help, bool required = true);

    // argv[0] is the subcommand's name (or the program's); the rest is parsed.
    [[nodiscard]] Expected<ParsedArgs> parse(int argc, char** argv) const;
    [[nodiscard]] std::string help() const;

private:
    struct Spec {
        std::string name;
        std::string help;
        bool takesValue;
        bool repeatable;
    };
    struct Positional {
        std::string name;
        std::string help;
        bool required;
    };
    [[nodiscard]] const Spec* find(const std::string& name) const;
    std::string usage_;
    std::string description_;
    std::vector<Spec> specs_;
    std::vector<Positional> positionals_;
};

} // namespace vl::cli
