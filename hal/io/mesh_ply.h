// mesh_ply.h - OUT/veins_mesh.ply: the vein tubes as a triangle mesh (PLY: vertex x y z nx ny
// nz float32 + red green blue uchar, face list uchar int vertex_indices; mm, left camera frame).
// The colours are the depth legend (pipeline/render/depth_colours.h).
#pragma once

#include <string>
#include <string_view>

#include "hal/io/ply_file.h"
#include "pipeline/stereo/tube_mesh.h"

namespace vl::io {

std::string formatMeshPly(const stereo::TubeMesh& mesh,
                          PlyFormat format = PlyFormat::BinaryLittleEndian,
                          std::string_view comment = {});

} // namespace vl::io
