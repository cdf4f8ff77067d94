#include "dmoe/audit/gltf_export.h"

#include <assimp/material.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <system_error>

#include "dmoe/audit/pictures.h"
#include "dmoe/core/error.h"
#include "dmoe/dataset/geometry.h"

namespace dmoe::audit {
namespace {

namespace fs = std::filesystem;
using dataset::Vec3;

enum Material : unsigned {
  kEgo,
  kVehicle,
  kEmergency,
  kWalker,
  kSignal,
  kProp,
  kLane,
  kFuture,
  kMaterialCount
};

struct MaterialSpec {
  const char* name;
  float r, g, b;
};
constexpr std::array<MaterialSpec, kMaterialCount> kMaterials = {{{"ego", 0.85f, 0.10f, 0.10f},
                                                                  {"vehicle", 0.20f, 0.45f, 0.85f},
                                                                  {"emergency_vehicle", 1.00f, 0.55f, 0.00f},
                                                                  {"walker", 0.25f, 0.75f, 0.25f},
                                                                  {"light_or_sign", 0.95f, 0.85f, 0.10f},
                                                                  {"prop_or_parked", 0.55f, 0.55f, 0.55f},
                                                                  {"lane_centre", 0.92f, 0.92f, 0.92f},
                                                                  {"ego_future", 0.45f, 1.00f, 0.60f}}};

struct MeshData {
  std::string name;
  unsigned material = kVehicle;
  std::vector<aiVector3D> vertices;
  std::vector<std::array<unsigned, 3>> faces;
};

// CARLA (left-handed, z up) relative to the ego -> glTF (right-handed, y up).
aiVector3D to_gltf(const Vec3& p, const Vec3& origin) {
  const Vec3 d = p - origin;
  return aiVector3D(static_cast<float>(d.x()), static_cast<float>(d.z()), static_cast<float>(d.y()));
}

void add_cuboid(MeshData& m, const Vec3& centre, const Vec3& half, const dataset::Mat3& rot,
                const Vec3& origin) {
  const unsigned base = static_cast<unsigned>(m.vertices.size());
  for (int i = 0; i < 8; ++i) {
    const Vec3 local((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                     (i & 4) ? half.z() : -half.z());
    m.vertices.push_back(to_gltf(centre + rot * local, origin));
  }
  // Six faces, two triangles each (the material is double-sided).
  static constexpr unsigned q[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : q) {
    m.faces.push_back({base + f[0], base + f[1], base + f[2]});
    m.faces.push_back({base + f[0], base + f[2], base + f[3]});
  }
}

unsigned material_of(const dataset::BoundingBox& b) {
  using dataset::BoxClass;
  switch (b.cls) {
    case BoxClass::kEgoVehicle:
      return kEgo;
    case BoxClass::kWalker:
      return kWalker;
    case BoxClass::kTrafficLight:
    case BoxClass::kTrafficSign:
      return kSignal;
    case BoxClass::kVehicle:
      break;
  }
  if (dataset::is_emergency_vehicle(b.type_id)) return kEmergency;
  if (b.is_static_vehicle() || b.type_id.rfind("static.", 0) == 0) return kProp;
  return kVehicle;
}

// Ribbon of half-width w along the points (z = ground + lift).
void add_ribbon(MeshData& m, const std::vector<Vec3>& pts, double w, const Vec3& origin) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 d = pts[i + 1] - pts[i];
    const double len = std::hypot(d.x(), d.y());
    if (len < 1e-6) continue;
    const Vec3 n(-d.y() / len * w, d.x() / len * w, 0);
    const unsigned base = static_cast<unsigned>(m.vertices.size());
    m.vertices.push_back(to_gltf(pts[i] + n, origin));
    m.vertices.push_back(to_gltf(pts[i] - n, origin));
    m.vertices.push_back(to_gltf(pts[i + 1] - n, origin));
    m.vertices.push_back(to_gltf(pts[i + 1] + n, origin));
    m.faces.push_back({base, base + 1, base + 2});
    m.faces.push_back({base, base + 2, base + 3});
  }
}

std::unique_ptr<aiScene> build_scene(const std::vector<MeshData>& meshes) {
  auto scene = std::make_unique<aiScene>();
  scene->mNumMaterials = kMaterialCount;
  scene->mMaterials = new aiMaterial*[kMaterialCount];
  for (unsigned k = 0; k < kMaterialCount; ++k) {
    auto* mat = new aiMaterial();
    const aiString name(kMaterials[k].name);
    mat->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor4D col(kMaterials[k].r, kMaterials[k].g, kMaterials[k].b, 1.0f);
    mat->AddProperty(&col, 1, AI_MATKEY_COLOR_DIFFUSE);
    mat->AddProperty(&col, 1, AI_MATKEY_BASE_COLOR);
    const int two_sided = 1;
    mat->AddProperty(&two_sided, 1, AI_MATKEY_TWOSIDED);
    scene->mMaterials[k] = mat;
  }
  scene->mNumMeshes = static_cast<unsigned>(meshes.size());
  scene->mMeshes = new aiMesh*[meshes.size()];
  scene->mRootNode = new aiNode("frame");
  scene->mRootNode->mNumChildren = static_cast<unsigned>(meshes.size());
  scene->mRootNode->mChildren = new aiNode*[meshes.size()];
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const MeshData& d = meshes[i];
    auto* m = new aiMesh();
    m->mName = aiString(d.name);
    m->mMaterialIndex = d.material;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = static_cast<unsigned>(d.vertices.size());
    m->mVertices = new aiVector3D[d.vertices.size()];
    for (std::size_t v = 0; v < d.vertices.size(); ++v) m->mVertices[v] = d.vertices[v];
    m->mNumFaces = static_cast<unsigned>(d.faces.size());
    m->mFaces = new aiFace[d.faces.size()];
    for (std::size_t f = 0; f < d.faces.size(); ++f) {
      m->mFaces[f].mNumIndices = 3;
      m->mFaces[f].mIndices = new unsigned[3]{d.faces[f][0], d.faces[f][1], d.faces[f][2]};
    }
    scene->mMeshes[i] = m;
    auto* node = new aiNode(d.name);
    node->mParent = scene->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{static_cast<unsigned>(i)};
    scene->mRootNode->mChildren[i] = node;
  }
  return scene;
}

}  // namespace

GltfStats export_gltf_scene(const dataset::AnnoFrame& frame, const std::vector<Vec3>& future,
                            const BevMap* map, double range_m, const fs::path& out_gltf) {
  if (frame.boxes.empty()) throw_data_error(frame.source, "bounding_boxes", "no ego box");
  GltfStats st;
  const Vec3 origin = frame.ego().location;
  std::vector<MeshData> meshes;

  for (const dataset::BoundingBox& b : frame.boxes) {
    if (std::hypot(b.location.x() - origin.x(), b.location.y() - origin.y()) > range_m * 1.5) continue;
    MeshData m;
    m.name = std::string(dataset::box_class_name(b.cls)) + "_" + b.id;
    m.material = material_of(b);
    Vec3 half = b.extent.cwiseMax(Vec3(0.1, 0.1, 0.1));
    if (b.cls == dataset::BoxClass::kTrafficLight && b.extent.isZero()) half = Vec3(0.3, 0.3, 0.6);
    add_cuboid(m, b.center, half, dataset::carla_rotation(b.rotation.x(), b.rotation.y(), b.rotation.z()),
               origin);
    meshes.push_back(std::move(m));
    ++st.boxes;
  }

  if (map) {
    std::size_t n = 0;
    for (const BevMap::Line& l : map->lines()) {
      if (l.max_x < origin.x() - range_m || l.min_x > origin.x() + range_m ||
          l.max_y < origin.y() - range_m || l.min_y > origin.y() + range_m)
        continue;
      // Runs of points inside the range.
      std::vector<Vec3> run;
      auto flush = [&] {
        if (run.size() >= 2) {
          MeshData m;
          m.name = "lane_" + std::to_string(n++);
          m.material = kLane;
          add_ribbon(m, run, 0.1, origin);
          if (!m.faces.empty()) {
            meshes.push_back(std::move(m));
            ++st.lanes;
          }
        }
        run.clear();
      };
      for (const auto& p : l.points) {
        if (std::hypot(p.x() - origin.x(), p.y() - origin.y()) > range_m) {
          flush();
          continue;
        }
        run.emplace_back(p.x(), p.y(), origin.z() + 0.02);
      }
      flush();
    }
  }

  if (!future.empty()) {
    MeshData m;
    m.name = "ego_future";
    m.material = kFuture;
    const dataset::Mat3 id = dataset::Mat3::Identity();
    for (std::size_t i = 4; i < future.size(); i += 5) {
      add_cuboid(m, future[i] + Vec3(0, 0, 0.15), Vec3(0.15, 0.15, 0.15), id, origin);
      ++st.future_markers;
    }
    if (!m.faces.empty()) meshes.push_back(std::move(m));
  }

  const std::unique_ptr<aiScene> scene = build_scene(meshes);
  st.meshes = meshes.size();
  st.nodes = meshes.size() + 1;

  // Export into a temporary folder beside the target, then rename into place.
  const fs::path dir = out_gltf.parent_path().empty() ? fs::path(".") : out_gltf.parent_path();
  const fs::path tmp = dir / (".gltf-" + out_gltf.stem().string() + ".partial");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw Error(ExitCode::kCantCreate, tmp.string(), "--gltf", "cannot create folder: " + ec.message());
  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), "gltf2", (tmp / out_gltf.filename()).string()) != aiReturn_SUCCESS) {
    const std::string why = exporter.GetErrorString();
    fs::remove_all(tmp, ec);
    throw Error(ExitCode::kIoErr, out_gltf.string(), "--gltf", "assimp glTF export failed: " + why);
  }
  std::vector<fs::path> written;
  for (const fs::directory_entry& e : fs::directory_iterator(tmp, ec)) written.push_back(e.path());
  // Buffers (.bin) first, the .gltf last: once the .gltf is in place, what it refers to is too.
  std::sort(written.begin(), written.end(), [](const fs::path& a, const fs::path& b) {
    const bool ga = a.extension() == ".gltf", gb = b.extension() == ".gltf";
    return ga != gb ? gb : a < b;
  });
  for (const fs::path& p : written) {
    fs::rename(p, dir / p.filename(), ec);
    if (ec)
      throw Error(ExitCode::kIoErr, (dir / p.filename()).string(), "--gltf",
                  "cannot rename: " + ec.message());
  }
  fs::remove_all(tmp, ec);
  for (auto it = written.rbegin(); it != written.rend(); ++it) st.files.push_back(it->filename().string());
  return st;
}

}  // namespace dmoe::audit
