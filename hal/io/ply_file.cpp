// ply_file.cpp
#include "hal/io/ply_file.h"

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>

#include "hal/io/atomic_file.h"
#include "hal/io/file_bytes.h"

namespace vl::io {

static_assert(std::endian::native == std::endian::little,
              "the binary PLY writer and reader assume a little-endian host");

namespace {

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Scalar> scalarOf(std::string_view name) {
    if (name == "char" || name == "int8")
        return Scalar::Int8;
    if (name == "uchar" || name == "uint8")
        return Scalar::UInt8;
    if (name == "short" || name == "int16")
        return Scalar::Int16;
    if (name == "ushort" || name == "uint16")
        return Scalar::UInt16;
    if (name == "int" || name == "int32")
        return Scalar::Int32;
    if (name == "uint" || name == "uint32")
        return Scalar::UInt32;
    if (name == "float" || name == "float32")
        return Scalar::Float32;
    if (name == "double" || name == "float64")
        return Scalar::Float64;
    return std::nullopt;
}

size_t sizeOf(Scalar s) {
    switch (s) {
    case Scalar::Int8:
    case Scalar::UInt8:
        return 1;
    case Scalar::Int16:
    case Scalar::UInt16:
        return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32:
        return 4;
    case Scalar::Float64:
        return 8;
    }
    return 0;
}

double decode(Scalar s, const char* p) {
    const auto get = [p]<class T>(T) {
        T v;
        std::memcpy(&v, p, sizeof v);
        return static_cast<double>(v);
    };
    switch (s) {
    case Scalar::Int8:
        return get(int8_t{});
    case Scalar::UInt8:
        return get(uint8_t{});
    case Scalar::Int16:
        return get(int16_t{});
    case Scalar::UInt16:
        return get(uint16_t{});
    case Scalar::Int32:
        return get(int32_t{});
    case Scalar::UInt32:
        return get(uint32_t{});
    case Scalar::Float32:
        return get(float{});
    case Scalar::Float64:
        return get(double{});
    }
    return 0;
}

struct Property {
    std::string name;
    Scalar type = Scalar::Float32;
    bool list = false;
    Scalar countType = Scalar::UInt8;
};

struct Element {
    std::string name;
    size_t count = 0;
    std::vector<Property> properties;
};

std::vector<std::string_view> words(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r'))
            ++i;
        const size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r')
            ++i;
        if (i > start)
            out.push_back(line.substr(start, i - start));
    }
    return out;
}

} // namespace

std::string formatPly(std::span<const cv::Point3f> points, PlyFormat format,
                      std::string_view comment) {
    std::string out = "ply\nformat ";
    out += format == PlyFormat::Ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
    if (!comment.empty()) {
        out += "comment ";
        for (const char c : comment)
            out += c == '\n' || c == '\r' ? ' ' : c;
        out += '\n';
    }
    out += "element vertex " + std::to_string(points.size()) + "\n";
    out += "property float x\nproperty float y\nproperty float z\nend_header\n";
    if (format == PlyFormat::BinaryLittleEndian) {
        const size_t header = out.size();
        out.resize(header + points.size() * 3 * sizeof(float));
        char* dst = out.data() + header;
        for (const cv::Point3f& p : points) {
            const float xyz[3] = {p.x, p.y, p.z};
            std::memcpy(dst, xyz, sizeof xyz);
            dst += sizeof xyz;
        }
        return out;
    }
    out.reserve(out.size() + points.size() * 30);
    char line[96];
    for (const cv::Point3f& p : points) {
        // Shortest round-trip form of each float: the ASCII file reads back exactly.
        char* end = line;
        for (const float v : {p.x, p.y, p.z}) {
            end = std::to_chars(end, line + sizeof line, v).ptr;
            *end++ = ' ';
        }
        end[-1] = '\n';
        out.append(line, static_cast<size_t>(end - line));
    }
    return out;
}

Status writePly(const std::filesystem::path& path, std::span<const cv::Point3f> points,
                PlyFormat format, std::string_view comment) {
    return writeFileAtomically(path, formatPly(points, format, comment));
}

Expected<std::vector<cv::Point3f>> parsePly(std::string_view bytes, const std::string& where) {
    const auto bad = [&](const std::string& what) { return Error::badInput(where + ": " + what); };
    // A UTF-8 byte order mark (a Windows editor's) before the magic line is skipped.
    size_t pos = bytes.size() - withoutByteOrderMark(bytes).size();
    const auto nextLine = [&](std::string_view& line) {
        if (pos >= bytes.size())
            return false;
        size_t end = bytes.find('\n', pos);
        if (end == std::string_view::npos)
            end = bytes.size();
        line = bytes.substr(pos, end - pos);
        pos = end + 1;
        return true;
    };
    std::string_view line;
    if (!nextLine(line) || words(line) != std::vector<std::string_view>{"ply"})
        return bad("not a PLY file (no 'ply' magic line)");
    bool ascii = false, haveFormat = false;
    std::vector<Element> elements;
    for (;;) {
        if (!nextLine(line))
            return bad("header without end_header");
        const auto w = words(line);
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info")
            continue;
        if (w[0] == "end_header")
            break;
        if (w[0] == "format") {
            if (w.size() != 3 || w[2] != "1.0")
                return bad("malformed format line");
            if (w[1] == "ascii")
                ascii = true;
            else if (w[1] != "binary_little_endian")
                return bad("format " + std::string(w[1]) +
                           " is not supported (ascii or binary_little_endian)");
            haveFormat = true;
        } else if (w[0] == "element") {
            size_t count = 0;
            if (w.size() != 3 ||
                std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ec != std::errc())
                return bad("malformed element line '" + std::string(line) + "'");
            elements.push_back({std::string(w[1]), count, {}});
        } else if (w[0] == "property") {
            if (elements.empty())
                return bad("property before any element");
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                auto ct = scalarOf(w[2]), it = scalarOf(w[3]);
                if (!ct || !it)
                    return bad("unknown type in '" + std::string(line) + "'");
                p = {std::string(w[4]), *it, true, *ct};
            } else if (w.size() == 3) {
                auto t = scalarOf(w[1]);
                if (!t)
                    return bad("unknown type in '" + std::string(line) + "'");
                p = {std::string(w[2]), *t, false, Scalar::UInt8};
            } else {
                return bad("malformed property line '" + std::string(line) + "'");
            }
            elements.back().properties.push_back(p);
        } else {
            return bad("unknown header line '" + std::string(line) + "'");
        }
    }
    if (!haveFormat)
        return bad("no format line");

    std::vector<cv::Point3f> points;
    for (const Element& e : elements) {
        const bool vertex = e.name == "vertex";
        int ix = -1, iy = -1, iz = -1;
        for (size_t i = 0; i < e.properties.size(); ++i) {
            const auto& p = e.properties[i];
            int* slot = p.name == "x" ? &ix : p.name == "y" ? &iy : p.name == "z" ? &iz : nullptr;
            if (vertex && slot && !p.list)
                *slot = static_cast<int>(i);
        }
        if (vertex && (ix < 0 || iy < 0 || iz < 0))
            return bad("vertex element without scalar x, y and z properties");
        if (vertex) {
            if (e.count > bytes.size()) // each vertex takes at least a byte: a corrupt count
                return bad("vertex count " + std::to_string(e.count) + " exceeds the file");
            points.reserve(e.count);
        }
        for (size_t item = 0; item < e.count; ++item) {
            double xyz[3] = {0, 0, 0};
            if (ascii) {
                if (!nextLine(line))
                    return bad("ends after " + std::to_string(item) + " of " +
                               std::to_string(e.count) + " " + e.name + " elements");
                // Without its line break the last value may be a cut one ("39" of "399.75").
                if (pos > bytes.size())
                    return bad(e.name + " " + std::to_string(item) +
                               " does not end with a line break: the file is cut short");
                const auto w = words(line);
                size_t k = 0;
                for (size_t i = 0; i < e.properties.size(); ++i) {
                    const auto& p = e.properties[i];
                    size_t n = 1;
                    if (p.list) {
                        if (k >= w.size() ||
                            std::from_chars(w[k].data(), w[k].data() + w[k].size(), n).ec !=
                                std::errc())
                            return bad("bad list count in " + e.name + " " + std::to_string(item));
                        ++k;
                    }
                    if (k + n > w.size())
                        return bad("too few values in " + e.name + " " + std::to_string(item));
                    if (!p.list && (static_cast<int>(i) == ix || static_cast<int>(i) == iy ||
                                    static_cast<int>(i) == iz)) {
                        double v = 0;
                        if (std::from_chars(w[k].data(), w[k].data() + w[k].size(), v).ec !=
                            std::errc())
                            return bad("bad number '" + std::string(w[k]) + "' in " + e.name + " " +
                                       std::to_string(item));
                        xyz[static_cast<int>(i) == ix ? 0 : static_cast<int>(i) == iy ? 1 : 2] = v;
                    }
                    k += n;
                }
            } else {
                for (size_t i = 0; i < e.properties.size(); ++i) {
                    const auto& p = e.properties[i];
                    size_t n = 1;
                    if (p.list) {
                        if (pos + sizeOf(p.countType) > bytes.size())
                            return bad("truncated in " + e.name + " " + std::to_string(item));
                        const double c = decode(p.countType, bytes.data() + pos);
                        pos += sizeOf(p.countType);
                        if (c < 0)
                            return bad("negative list count in " + e.name);
                        n = static_cast<size_t>(c);
                    }
                    if (pos + n * sizeOf(p.type) > bytes.size())
                        return bad("truncated: ends in " + e.name + " " + std::to_string(item) +
                                   " of " + std::to_string(e.count));
                    if (!p.list && (static_cast<int>(i) == ix || static_cast<int>(i) == iy ||
                                    static_cast<int>(i) == iz))
                        xyz[static_cast<int>(i) == ix   ? 0
                            : static_cast<int>(i) == iy ? 1
                                                        : 2] = decode(p.type, bytes.data() + pos);
                    pos += n * sizeOf(p.type);
                }
            }
            if (vertex)
                points.emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                                    static_cast<float>(xyz[2]));
        }
    }
    return points;
}

Expected<std::vector<cv::Point3f>> readPly(const std::filesystem::path& path) {
    // A skin scan of a 1280x1024 view is about 30 MiB.
    auto bytes = readFileBytes(path, uintmax_t{1} << 30U);
    if (!bytes)
        return bytes.error();
    return parsePly(*bytes, path.string());
}

} // namespace vl::io
