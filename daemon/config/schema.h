// schema.h - the strict TOML binding: every section and key veinlight knows, with its type,
// range, unit and documentation, bound to a field of a config struct.
//
// Loading walks the parsed TOML document and the schema together: an unknown section or key,
// a wrong type or a value out of range becomes an error naming file, line, column and key.
// Config loading is not on a hot path, so std::function and strings are fine here.
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "pipeline/base/expected.h"

namespace vl::config {

// One key of one section.
struct KeySchema {
    std::string name;
    std::string doc;
    std::string unit;     // "ms", "mm", "px", ... or empty
    std::string typeName; // "integer", "float", "boolean", "string"
    std::string allowed;  // "10 .. 2000", "\"png\" | \"null\"", ...
    // Checks and assigns a TOML value; the string names what went wrong (without location).
    std::function<std::string(const toml::node&)> assign;
    // The current value, as TOML text.
    std::function<std::string()> show;
};

// Fluent helpers returned by SectionSchema::add, to state the range and docs of a key.
template <class T>
class KeyBuilder;

class SectionSchema {
public:
    SectionSchema(std::string name, std::string doc)
        : name_(std::move(name))
        , doc_(std::move(doc)) {}

    [[nodiscard]] const std::string& name() const { return name_; }
    [[nodiscard]] const std::string& doc() const { return doc_; }
    [[nodiscard]] const std::vector<std::unique_ptr<KeySchema>>& keys() const { return keys_; }
    [[nodiscard]] const KeySchema* find(std::string_view key) const;

    KeyBuilder<bool> add(std::string name, bool& field);
    KeyBuilder<int64_t> add(std::string name, int64_t& field);
    KeyBuilder<int> add(std::string name, int& field);
    KeyBuilder<double> add(std::string name, double& field);
    KeyBuilder<float> add(std::string name, float& field);
    KeyBuilder<std::string> add(std::string name, std::string& field);
    // An enumeration, written as one of the given names.
    template <class E>
    void addChoice(std::string name, E& field, std::vector<std::pair<std::string, E>> choices,
                   std::string doc);

private:
    KeySchema& newKey(std::string name);
    std::string name_;
    std::string doc_;
    std::vector<std::unique_ptr<KeySchema>> keys_;
};

class Schema {
public:
    SectionSchema& section(std::string name, std::string doc);
    [[nodiscard]] const SectionSchema* find(std::string_view name) const;
    [[nodiscard]] const std::vector<std::unique_ptr<SectionSchema>>& sections() const {
        return sections_;
    }

private:
    std::vector<std::unique_ptr<SectionSchema>> sections_;
};

// Range / choice builders. Each adds its check to the key's assign function.
template <class T>
class KeyBuilder {
public:
    KeyBuilder(KeySchema& key, T& field)
        : key_(key)
        , field_(field) {}
    KeyBuilder& doc(std::string text) {
        key_.doc = std::move(text);
        return *this;
    }
    KeyBuilder& unit(std::string u) {
        key_.unit = std::move(u);
        return *this;
    }
    // Numeric keys: inclusive range.
    KeyBuilder& range(T lo, T hi);
    // String keys: one of these values.
    KeyBuilder& oneOf(std::initializer_list<const char*> choices);
    // String keys: must not be empty.
    KeyBuilder& nonEmpty();

private:
    void chain(std::function<std::string(const T&)> check);
    KeySchema& key_;
    T& field_;
    std::vector<std::function<std::string(const T&)>> checks_;
};

template <class E>
void SectionSchema::addChoice(std::string name, E& field,
                              std::vector<std::pair<std::string, E>> choices, std::string doc) {
    KeySchema& k = newKey(std::move(name));
    k.doc = std::move(doc);
    k.typeName = "string";
    for (const auto& c : choices)
        k.allowed += (k.allowed.empty() ? "\"" : " | \"") + c.first + "\"";
    const std::string allowed = k.allowed;
    k.assign = [&field, choices, allowed](const toml::node& n) -> std::string {
        if (!n.is_string())
            return "expected string";
        for (const auto& c : choices)
            if (c.first == **n.as_string()) {
                field = c.second;
                return {};
            }
        return "value \"" + **n.as_string() + "\" is not one of " + allowed;
    };
    k.show = [&field, choices]() -> std::string {
        for (const auto& c : choices)
            if (c.second == field)
                return "\"" + c.first + "\"";
        return "\"\"";
    };
}

} // namespace vl::config
