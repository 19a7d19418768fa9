// schema.cpp - typed assignment and checks for the TOML binding.
#include "daemon/config/schema.h"

#include <cmath>
#include <sstream>

namespace vl::config {

namespace {

template <class T>
std::string formatValue(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
        return v ? "true" : "false";
    } else if constexpr (std::is_same_v<T, std::string>) {
        std::ostringstream os;
        os << toml::value<std::string>(v);
        return os.str();
    } else if constexpr (std::is_floating_point_v<T>) {
        std::ostringstream os;
        os << toml::value<double>(static_cast<double>(v));
        return os.str();
    } else {
        return std::to_string(v);
    }
}

template <class T>
const char* typeNameOf() {
    if constexpr (std::is_same_v<T, bool>)
        return "boolean";
    else if constexpr (std::is_same_v<T, std::string>)
        return "string";
    else if constexpr (std::is_floating_point_v<T>)
        return "float";
    else
        return "integer";
}

const char* tomlTypeName(const toml::node& n) {
    switch (n.type()) {
    case toml::node_type::string:
        return "string";
    case toml::node_type::integer:
        return "integer";
    case toml::node_type::floating_point:
        return "float";
    case toml::node_type::boolean:
        return "boolean";
    case toml::node_type::table:
        return "table";
    case toml::node_type::array:
        return "array";
    default:
        return "date/time";
    }
}

// Converts a TOML node to T, or returns a message.
template <class T>
std::string convert(const toml::node& n, T& out) {
    const std::string wrong =
        std::string("expected ") + typeNameOf<T>() + ", got " + tomlTypeName(n);
    if constexpr (std::is_same_v<T, bool>) {
        if (!n.is_boolean())
            return wrong;
        out = **n.as_boolean();
    } else if constexpr (std::is_same_v<T, std::string>) {
        if (!n.is_string())
            return wrong;
        out = **n.as_string();
    } else if constexpr (std::is_floating_point_v<T>) {
        // An integer is a fine float ("budget = 10" for 10.0).
        if (n.is_floating_point())
            out = static_cast<T>(**n.as_floating_point());
        else if (n.is_integer())
            out = static_cast<T>(**n.as_integer());
        else
            return wrong;
        if (!std::isfinite(static_cast<double>(out)))
            return "value must be finite";
    } else {
        if (!n.is_integer())
            return wrong;
        const int64_t v = **n.as_integer();
        if (v < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
            v > static_cast<int64_t>(std::numeric_limits<T>::max()))
            return "value " + std::to_string(v) + " does not fit";
        out = static_cast<T>(v);
    }
    return {};
}

} // namespace

const KeySchema* SectionSchema::find(std::string_view key) const {
    for (const auto& k : keys_)
        if (k->name == key)
            return k.get();
    return nullptr;
}

KeySchema& SectionSchema::newKey(std::string name) {
    keys_.push_back(std::make_unique<KeySchema>());
    keys_.back()->name = std::move(name);
    return *keys_.back();
}

#define VL_SCHEMA_ADD(T)                                                                           \
    KeyBuilder<T> SectionSchema::add(std::string name, T& field) {                                 \
        KeySchema& k = newKey(std::move(name));                                                    \
        k.typeName = typeNameOf<T>();                                                              \
        k.assign = [&field](const toml::node& n) {                                                 \
            T v{};                                                                                 \
            std::string err = convert(n, v);                                                       \
            if (err.empty())                                                                       \
                field = v;                                                                         \
            return err;                                                                            \
        };                                                                                         \
        k.show = [&field] { return formatValue(field); };                                          \
        return KeyBuilder<T>(k, field);                                                            \
    }
VL_SCHEMA_ADD(bool)
VL_SCHEMA_ADD(int64_t)
VL_SCHEMA_ADD(int)
VL_SCHEMA_ADD(double)
VL_SCHEMA_ADD(float)
VL_SCHEMA_ADD(std::string)
#undef VL_SCHEMA_ADD

template <class T>
void KeyBuilder<T>::chain(std::function<std::string(const T&)> check) {
    checks_.push_back(std::move(check));
    // Re-wrap assign: convert, run every check, and only then store.
    T& field = field_;
    auto checks = checks_;
    key_.assign = [&field, checks](const toml::node& n) {
        T v{};
        std::string err = convert(n, v);
        if (!err.empty())
            return err;
        for (const auto& c : checks) {
            err = c(v);
            if (!err.empty())
                return err;
        }
        field = v;
        return std::string();
    };
}

template <class T>
KeyBuilder<T>& KeyBuilder<T>::range(T lo, T hi) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
        key_.allowed = formatValue(lo) + " .. " + formatValue(hi);
        chain([lo, hi](const T& v) -> std::string {
            if (v < lo || v > hi)
                return "value " + formatValue(v) + " out of range " + formatValue(lo) + " .. " +
                       formatValue(hi);
            return {};
        });
    }
    return *this;
}

template <class T>
KeyBuilder<T>& KeyBuilder<T>::oneOf(std::initializer_list<const char*> choices) {
    if constexpr (std::is_same_v<T, std::string>) {
        std::vector<std::string> list(choices.begin(), choices.end());
        std::string allowed;
        for (const auto& c : list)
            allowed += (allowed.empty() ? "\"" : " | \"") + c + "\"";
        key_.allowed = allowed;
        chain([list, allowed](const std::string& v) -> std::string {
            for (const auto& c : list)
                if (v == c)
                    return {};
            return "value \"" + v + "\" is not one of " + allowed;
        });
    }
    return *this;
}

template <class T>
KeyBuilder<T>& KeyBuilder<T>::nonEmpty() {
    if constexpr (std::is_same_v<T, std::string>) {
        if (key_.allowed.empty())
            key_.allowed = "non-empty";
        chain([](const std::string& v) -> std::string {
            return v.empty() ? "must not be empty" : "";
        });
    }
    return *this;
}

template class KeyBuilder<bool>;
template class KeyBuilder<int64_t>;
template class KeyBuilder<int>;
template class KeyBuilder<double>;
template class KeyBuilder<float>;
template class KeyBuilder<std::string>;

SectionSchema& Schema::section(std::string name, std::string doc) {
    sections_.push_back(std::make_unique<SectionSchema>(std::move(name), std::move(doc)));
    return *sections_.back();
}

const SectionSchema* Schema::find(std::string_view name) const {
    for (const auto& s : sections_)
        if (s->name() == name)
            return s.get();
    return nullptr;
}

} // namespace vl::config
