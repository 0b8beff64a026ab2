#include "render/mesh/ply.h"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/big_vector.h"
#include "core/error.h"

namespace penrelief::mesh {
namespace {

template <typename T>
void Put(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  out.append(buf, sizeof(T));
}

template <typename T>
T Get(std::string_view bytes, size_t& pos, const std::string& name) {
  if (pos + sizeof(T) > bytes.size()) ThrowData(name + ": PLY data ends early");
  T value;
  std::memcpy(&value, bytes.data() + pos, sizeof(T));
  pos += sizeof(T);
  return value;
}

}  // namespace

std::string EncodePly(const SurfaceMesh& mesh, const std::vector<std::string>& comments) {
  std::string out;
  char buf[256];
  out += "ply\nformat binary_little_endian 1.0\n";
  std::snprintf(buf, sizeof buf, "comment origin %.3f %.3f\n", mesh.originXY.x, mesh.originXY.y);
  out += buf;
  for (const std::string& c : comments) out += "comment " + c + "\n";
  out += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "property float nx\nproperty float ny\nproperty float nz\n";
  out += "property double u\nproperty double v\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar uint vertex_indices\nend_header\n";
  out.reserve(out.size() + mesh.positions.size() * 52 + mesh.triangles.size() * 13);
  AdviseHugePages(out.data(), out.capacity());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    Put(out, mesh.positions[i].x);
    Put(out, mesh.positions[i].y);
    Put(out, mesh.positions[i].z);
    Put(out, mesh.normals[i].x);
    Put(out, mesh.normals[i].y);
    Put(out, mesh.normals[i].z);
    Put(out, mesh.uvs[i].x);
    Put(out, mesh.uvs[i].y);
  }
  for (const auto& t : mesh.triangles) {
    Put(out, static_cast<uint8_t>(3));
    for (uint32_t v : t) Put(out, v);
  }
  return out;
}

SurfaceMesh DecodePly(std::string_view bytes, const std::string& name) {
  size_t end = bytes.find("end_header\n");
  if (bytes.substr(0, 4) != "ply\n" || end == std::string_view::npos)
    ThrowData(name + ": not a PLY file");
  std::istringstream header{std::string(bytes.substr(0, end))};
  SurfaceMesh mesh;
  size_t nv = 0, nf = 0;
  std::string line;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian")
        ThrowData(name + ": PLY format '" + fmt + "' is not supported");
    } else if (word == "comment") {
      std::string key;
      ls >> key;
      if (key == "origin") ls >> mesh.originXY.x >> mesh.originXY.y;
    } else if (word == "element") {
      std::string what;
      size_t count = 0;
      ls >> what >> count;
      (what == "vertex" ? nv : nf) = count;
    }
  }
  size_t pos = end + std::strlen("end_header\n");
  mesh.positions.resize(nv);
  mesh.normals.resize(nv);
  mesh.uvs.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) mesh.positions[i][k] = Get<double>(bytes, pos, name);
    for (int k = 0; k < 3; ++k) mesh.normals[i][k] = Get<float>(bytes, pos, name);
    for (int k = 0; k < 2; ++k) mesh.uvs[i][k] = Get<double>(bytes, pos, name);
  }
  mesh.triangles.resize(nf);
  for (size_t f = 0; f < nf; ++f) {
    if (Get<uint8_t>(bytes, pos, name) != 3) ThrowData(name + ": PLY face is not a triangle");
    for (int k = 0; k < 3; ++k) {
      uint32_t v = Get<uint32_t>(bytes, pos, name);
      if (v >= nv) ThrowData(name + ": PLY face refers to a missing vertex");
      mesh.triangles[f][k] = v;
    }
  }
  BuildEdges(mesh);
  return mesh;
}

}  // namespace penrelief::mesh
