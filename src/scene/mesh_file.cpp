#include "scene/mesh_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#ifdef RIVULET_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

namespace rivulet {

namespace {

#ifdef RIVULET_HAVE_ASSIMP
/// Appends the triangles of `node` and its children, in world coordinates of the file.
void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, MeshDef& out,
             std::map<Vec3d, uint32_t>& welded, size_t& other_primitives) {
    const aiMatrix4x4 transform = parent * node.mTransformation;
    for (unsigned m = 0; m < node.mNumMeshes; ++m) {
        const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices != 3) {
                ++other_primitives;
                continue;
            }
            std::array<uint32_t, 3> triangle{};
            for (int k = 0; k < 3; ++k) {
                const aiVector3D p = transform * mesh.mVertices[face.mIndices[k]];
                const Vec3d v{p.x, p.y, p.z};
                const auto [it, added] = welded.emplace(v, static_cast<uint32_t>(out.vertices.size()));
                if (added) out.vertices.push_back(v);
                triangle[k] = it->second;
            }
            out.triangles.push_back(triangle);
        }
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], transform, out, welded, other_primitives);
}
#endif

}  // namespace

bool mesh_files_supported() {
#ifdef RIVULET_HAVE_ASSIMP
    return true;
#else
    return false;
#endif
}

MeshDef read_mesh_file(const std::string& path) {
    if (!mesh_files_supported())
        throw MeshFileError("this build has no mesh support (it was built without Assimp, libassimp-dev); "
                            "use box, sphere or polygon obstacles");
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw MeshFileError("no such file");
    if (fs::is_directory(path, ec)) throw MeshFileError("is a directory, not a mesh file");
    std::string extension = fs::path(path).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
    if (extension != ".obj" && extension != ".stl")
        throw MeshFileError("expected an OBJ or STL file (.obj, .stl), got \"" + extension + "\"");
    if (!std::ifstream(path, std::ios::binary)) throw MeshFileError(std::string("cannot open: ") + std::strerror(errno));
#ifdef RIVULET_HAVE_ASSIMP
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
    if (!scene || !scene->mRootNode) throw MeshFileError(std::string("cannot read: ") + importer.GetErrorString());
    MeshDef mesh;
    std::map<Vec3d, uint32_t> welded;
    size_t other = 0;
    collect(*scene, *scene->mRootNode, aiMatrix4x4(), mesh, welded, other);
    if (other > 0)
        throw MeshFileError("has " + std::to_string(other) + " lines or points; a mesh obstacle takes triangles only");
    if (mesh.triangles.empty()) throw MeshFileError("holds no triangles");
    return mesh;
#else
    return {};
#endif
}

}  // namespace rivulet
