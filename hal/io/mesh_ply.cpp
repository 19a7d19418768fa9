// mesh_ply.cpp - see mesh_ply.h.
#include "hal/io/mesh_ply.h"

#include <bit>
#include <cstring>
#include <sstream>

namespace vl::io {

static_assert(std::endian::native == std::endian::little,
              "the binary PLY writer assumes a little-endian host");

namespace {

template <class T>
void put(std::string& out, T v) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    out.append(bytes, sizeof(T));
}

} // namespace

std::string formatMeshPly(const stereo::TubeMesh& mesh, PlyFormat format,
                          std::string_view comment) {
    const bool binary = format == PlyFormat::BinaryLittleEndian;
    std::ostringstream header;
    header << "ply\n" << (binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n");
    if (!comment.empty())
        header << "comment " << comment << "\n";
    header << "element vertex " << mesh.vertices.size() << "\n"
           << "property float x\nproperty float y\nproperty float z\n"
           << "property float nx\nproperty float ny\nproperty float nz\n"
           << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
           << "element face " << mesh.faces.size() << "\n"
           << "property list uchar int vertex_indices\n"
           << "end_header\n";
    std::string out = header.str();
    const bool haveNormals = mesh.normals.size() == mesh.vertices.size();
    const bool haveColours = mesh.colours.size() == mesh.vertices.size();
    if (binary) {
        out.reserve(out.size() + mesh.vertices.size() * 27 + mesh.faces.size() * 13);
        for (size_t i = 0; i < mesh.vertices.size(); ++i) {
            const cv::Vec3f& v = mesh.vertices[i];
            const cv::Vec3f n = haveNormals ? mesh.normals[i] : cv::Vec3f(0, 0, 0);
            const cv::Vec3b c = haveColours ? mesh.colours[i] : cv::Vec3b(255, 255, 255);
            for (int k = 0; k < 3; ++k)
                put(out, v[k]);
            for (int k = 0; k < 3; ++k)
                put(out, n[k]);
            put(out, c[2]); // red, green, blue from BGR
            put(out, c[1]);
            put(out, c[0]);
        }
        for (const auto& f : mesh.faces) {
            put(out, static_cast<uint8_t>(3));
            for (const uint32_t i : f)
                put(out, static_cast<int32_t>(i));
        }
        return out;
    }
    std::ostringstream body;
    body.precision(7);
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const cv::Vec3f& v = mesh.vertices[i];
        const cv::Vec3f n = haveNormals ? mesh.normals[i] : cv::Vec3f(0, 0, 0);
        const cv::Vec3b c = haveColours ? mesh.colours[i] : cv::Vec3b(255, 255, 255);
        body << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << n[0] << ' ' << n[1] << ' ' << n[2]
             << ' ' << static_cast<int>(c[2]) << ' ' << static_cast<int>(c[1]) << ' '
             << static_cast<int>(c[0]) << '\n';
    }
    for (const auto& f : mesh.faces)
        body << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
    return out + body.str();
}

} // namespace vl::io
